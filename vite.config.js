// The app lives in web/; `vite build` writes a static folder to web/dist that
// works offline (every asset, the wasm included, is local).
import { defineConfig } from 'vite';

export default defineConfig({
  root: 'web',
  base: './',
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 1500,
  },
  worker: { format: 'es' },
  preview: { host: '127.0.0.1', port: 4173, strictPort: true },
  server: { host: '127.0.0.1' },
  test: {
    root: '.',
    include: ['web/test/**/*.test.js'],
    environment: 'node',
    testTimeout: 60_000,
  },
});
