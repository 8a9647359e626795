#!/usr/bin/env bash
# Build everything and serve the offline demo: installs what is missing (wasm
# target, pinned wasm-bindgen CLI, npm packages), builds the wasm module and the
# static site, then serves web/dist on http://localhost:4173.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup-web.sh
npm run build
exec node_modules/.bin/vite preview --port 4173 --strictPort
