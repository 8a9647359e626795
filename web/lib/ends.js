// The head, hands and feet a person marks (the core's `ends` option): what
// each of the five marks is, and the forms the option may be given in.
// The core checks the points themselves (count, finite, apart on the surface)
// and says what is wrong; this module only brings them to the core's form.

/** The five marks in the core's order, with what the page asks for each. Either hand or foot first. */
export const MARKS = Object.freeze([
  { role: 'head', prompt: 'Click the top of the head' },
  { role: 'hand', prompt: 'Click the tip of one hand' },
  { role: 'hand', prompt: 'Click the tip of the other hand' },
  { role: 'foot', prompt: 'Click the tip of one foot' },
  { role: 'foot', prompt: 'Click the tip of the other foot' },
]);

/**
 * The `ends` option as the core reads it (five `[x, y, z]` or 15 numbers,
 * plain arrays): from those, a typed array of 15, or the command line's text
 * `x,y,z;x,y,z;x,y,z;x,y,z;x,y,z`. Undefined and null stay undefined (no marks).
 */
export function endsOption(value) {
  if (value === undefined || value === null) return undefined;
  if (typeof value === 'string') return parseEnds(value);
  if (ArrayBuffer.isView(value)) return Array.from(value);
  if (Array.isArray(value)) return value.map((p) => (ArrayBuffer.isView(p) ? Array.from(p) : p));
  throw new TypeError('ends must be five points [x, y, z] (head, hand, hand, foot, foot), 15 numbers, or "x,y,z;…"');
}

/** `x,y,z;x,y,z;…` (the CLI's `--ends`) as five `[x, y, z]`; an error in words otherwise. */
export function parseEnds(text) {
  const points = text.trim().split(';').map((p) => p.trim().split(',').map((x) => (x.trim() === '' ? NaN : Number(x))));
  if (points.length !== 5 || points.some((p) => p.length !== 3 || p.some((x) => !Number.isFinite(x)))) {
    throw new Error(`the marked ends '${text}' are not five points: give x,y,z;x,y,z;x,y,z;x,y,z;x,y,z (head, hand, hand, foot, foot)`);
  }
  return points;
}

/** Five points as the CLI's `--ends` text (what the page shows for copying to the command line). */
export function formatEnds(points, digits = 4) {
  return points.map((p) => p.map((x) => Number(x.toFixed(digits))).join(',')).join(';');
}
