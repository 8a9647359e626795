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
