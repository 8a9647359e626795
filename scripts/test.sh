#!/usr/bin/env bash
# Every test of the project, from a fresh checkout. Installs what is missing
# (and skips what is already there at the right version), then runs:
# formatting, lints, the core's wasm32 build, the Rust tests (which validate the
# rigged GLB with the Khronos validator from node_modules), the web build, and
# the JavaScript tests (vitest, then Playwright in Debian's Chromium).
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n== %s\n' "$*"; }

step "toolchain"
rustup component list --installed 2>/dev/null | grep -q '^rustfmt' || rustup component add rustfmt
rustup component list --installed 2>/dev/null | grep -q '^clippy' || rustup component add clippy

# The wasm target, the pinned wasm-bindgen CLI, Chromium and the npm packages.
step "setup (skipped where already installed)"
./scripts/setup-web.sh

step "format"
cargo fmt --all -- --check

step "lints"
cargo clippy --workspace --all-targets -- -D warnings

step "the core builds for the browser (wasm32-unknown-unknown)"
cargo build -p isorig-core --target wasm32-unknown-unknown --release

step "Rust tests"
cargo test --workspace

step "web: build (wasm + vite)"
npm run build

step "web: tests (vitest, Playwright)"
npm test
