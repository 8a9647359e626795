// The retargeting module lives in the library (lib/retarget.js); the page's
// modules import it from here.
export * from './lib/retarget.js';
