// How sure the core is of a skeleton, for the page: the tiers the joints are
// coloured by and the doubt warning the banner shows. Pure functions (the
// page, the viewer and the tests share them).

/**
 * The core calls a skeleton doubtful below 0.5 (`DOUBTFUL` in
 * crates/isorig-core/src/skeleton/confidence.rs) and warns; a joint under it
 * is shown as doubtful too. 0.75 splits the rest: a joint whose cues are all
 * in range scores 1, one cue a tolerance past its range halves it, so above
 * 0.75 no cue is more than about half a tolerance out.
 */
export const DOUBTFUL = 0.5;
export const SURE = 0.75;

/** The tiers, most sure first: key, words for the legend, colour (hex). */
export const TIERS = [
  { key: 'sure', words: `sure (≥ ${SURE})`, colour: 0x3fb950 },
  { key: 'unsure', words: `unsure (${DOUBTFUL}–${SURE})`, colour: 0xf2a33a },
  { key: 'doubtful', words: `doubtful (< ${DOUBTFUL})`, colour: 0xf85149 },
];

/** The tier key of a confidence in [0, 1]; null when there is none (an older file, or not a number). */
export function tierOf(confidence) {
  if (typeof confidence !== 'number' || Number.isNaN(confidence)) return null;
  if (confidence >= SURE) return 'sure';
  if (confidence >= DOUBTFUL) return 'unsure';
  return 'doubtful';
}

/** The colour (hex) of a tier key. */
export function colourOf(tier) {
  return TIERS.find((t) => t.key === tier)?.colour;
}

/**
 * What the core begins its doubt warnings with (confidence.rs
 * `Assessment::warning`): of a doubtful skeleton, or of one sure of itself
 * whose trunk's joints are doubtful (a chibi's head found at a foot).
 */
const DOUBT_PREFIXES = ['the skeleton is doubtful', "the trunk's joints are doubtful"];

/**
 * The warnings split into the core's doubt warning (or null) and the others,
 * in their order: the page shows the first as a banner above the rest.
 */
export function splitDoubt(warnings) {
  const doubt = warnings.find((w) => DOUBT_PREFIXES.some((p) => w.startsWith(p))) ?? null;
  return { doubt, others: warnings.filter((w) => w !== doubt) };
}

/**
 * Whether the core's doubt warning says left and right may be swapped
 * (confidence.rs `Assessment::warning`, the feet read two ways): the
 * banner then offers the swap, the way out of that doubt.
 */
export function offersSwap(doubt) {
  return typeof doubt === 'string' && /\bleft and right may be swapped\b/.test(doubt);
}

/** How many joints fall in each tier: { sure, unsure, doubtful } (joints without a number left out). */
export function countTiers(joints) {
  const counts = { sure: 0, unsure: 0, doubtful: 0 };
  for (const c of Object.values(joints ?? {})) {
    const tier = tierOf(c);
    if (tier) counts[tier] += 1;
  }
  return counts;
}
