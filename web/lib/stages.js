// The pipeline's stages (as `progress` reports them) in words for people.

export const STAGES = ['load', 'surface', 'geodesic', 'isolines', 'joints'];

export const STAGE_WORDS = {
  mannequin: 'Building the mannequin',
  reading: 'Reading the file',
  fetch: 'Fetching the model',
  load: 'Loading and cleaning the mesh',
  surface: 'Choosing the working surface',
  geodesic: 'Geodesic distances and extremities',
  isolines: 'Isolines and centrelines',
  joints: 'Placing the joints',
  weights: 'Skin weights',
  export: 'Writing the GLB',
};

/**
 * Progress of one run, in words and as a place on a bar of STAGES.length
 * steps. The pipeline tries working surfaces one after another until one
 * shows a human, and each new try reports "surface" again: from the second
 * on it says so, and the bar does not go back.
 * @returns {(stage: string) => { words: string, at: number }}
 */
export function progressOfRun() {
  let tries = 0;
  let furthest = 0;
  return (stage) => {
    if (stage === 'surface') tries += 1;
    const at = stage === 'weights' || stage === 'export'
      ? STAGES.length + 0.5
      : STAGES.includes(stage) ? STAGES.indexOf(stage) + 0.5 : 0;
    furthest = Math.max(furthest, at);
    const words = stage === 'surface' && tries > 1
      ? `Trying another working surface (${tries})`
      : STAGE_WORDS[stage] ?? stage;
    return { words, at: furthest };
  };
}
