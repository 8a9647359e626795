// The app lives in web/; `vite build` writes a static folder to web/dist that
// works offline (every asset, the wasm included, is local). One build, five
// entries: the demo page (index.html), the embedding example (embed.html), and
// the library modules `lib/isorig.js` (extractSkeleton), `lib/isorig-viewer.js`
// (the <isorig-viewer> element) and `lib/isorig-clips.js` (clips retargeted
// onto a rig, baked into its GLB), with their exports kept.
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';

const web = (path) => fileURLToPath(new URL(`./web/${path}`, import.meta.url));
const LIBRARY = { isorig: web('lib/index.js'), 'isorig-viewer': web('lib/element.js'), 'isorig-clips': web('lib/animation.js') };
const EXAMPLE_OBJ = 'examples/walker.obj';

/** The example page's model, made from the wasm mannequin (a walking pose), never a bench file. */
async function exampleObj() {
  const { initSync, mannequin } = await import('./web/pkg/isorig_wasm.js');
  const { meshToObj } = await import('./web/obj.js');
  initSync({ module: readFileSync(web('pkg/isorig_wasm_bg.wasm')) });
  const m = mannequin('stride', 0.03);
  return meshToObj(m.positions, m.indices);
}

/** Serves (dev) and emits (build) `examples/walker.obj`. */
function exampleModel() {
  return {
    name: 'isorig-example-model',
    configureServer(server) {
      server.middlewares.use(`/${EXAMPLE_OBJ}`, async (_req, res) => {
        res.setHeader('Content-Type', 'text/plain');
        res.end(await exampleObj());
      });
    },
    async generateBundle() {
      this.emitFile({ type: 'asset', fileName: EXAMPLE_OBJ, source: await exampleObj() });
    },
  };
}

export default defineConfig({
  root: 'web',
  base: './',
  // Several pages, no client-side routing: a missing file is a 404, not index.html.
  appType: 'mpa',
  plugins: [exampleModel()],
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 1500,
    rolldownOptions: {
      input: { index: web('index.html'), embed: web('embed.html'), ...LIBRARY },
      // Library entries keep their exports (an app build would drop them).
      preserveEntrySignatures: 'exports-only',
      output: {
        entryFileNames: (chunk) => (chunk.name in LIBRARY ? 'lib/[name].js' : 'assets/[name]-[hash].js'),
      },
    },
  },
  worker: { format: 'es' },
  preview: { host: '127.0.0.1', port: 4173, strictPort: true },
  server: { host: '127.0.0.1' },
  test: {
    root: '.',
    include: ['tests/wasm/**/*.test.js'],
    environment: 'node',
    testTimeout: 60_000,
  },
});
