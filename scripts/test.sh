#!/usr/bin/env bash
# Every test of the project, from a fresh checkout. Installs what is missing
# (and skips what is already there at the right version), then runs:
# formatting, lints, the Rust tests, and the core's wasm32 build.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n== %s\n' "$*"; }

step "toolchain"
rustup component list --installed 2>/dev/null | grep -q '^rustfmt' || rustup component add rustfmt
rustup component list --installed 2>/dev/null | grep -q '^clippy' || rustup component add clippy
rustup target list --installed | grep -q '^wasm32-unknown-unknown$' || rustup target add wasm32-unknown-unknown

step "format"
cargo fmt --all -- --check

step "lints"
cargo clippy --workspace --all-targets -- -D warnings

step "the core builds for the browser (wasm32-unknown-unknown)"
cargo build -p isorig-core --target wasm32-unknown-unknown --release

step "Rust tests"
cargo test --workspace

# ---- web side (crates/isorig-wasm, web/): added for the browser app ----------
# Installs the wasm-bindgen CLI, Chromium and the npm packages when missing,
# builds the wasm module and the static site, then runs vitest and Playwright.
step "web: setup"
./scripts/setup-web.sh

step "web: build (wasm + vite)"
npm run build

step "web: tests (vitest, Playwright)"
npm test
# ---- end of the web side -------------------------------------------------------
