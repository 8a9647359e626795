#!/usr/bin/env bash
# Installs what the web side (crates/isorig-wasm, web/) needs on a fresh
# machine, skipping each step that is already done at the right version:
# the wasm32 target, the wasm-bindgen CLI (same version as the crate pinned in
# Cargo.lock), Debian's Chromium for the end-to-end tests, and the npm packages.
set -euo pipefail
cd "$(dirname "$0")/.."

WASM_BINDGEN_VERSION=0.2.130
step() { printf '\n== setup-web: %s\n' "$*"; }

step "wasm32 target"
if rustup target list --installed | grep -q '^wasm32-unknown-unknown$'; then
  echo "already installed"
else
  rustup target add wasm32-unknown-unknown
fi

step "wasm-bindgen CLI $WASM_BINDGEN_VERSION"
if command -v wasm-bindgen >/dev/null 2>&1 &&
  wasm-bindgen --version | grep -q " $WASM_BINDGEN_VERSION\$"; then
  echo "already installed"
else
  # Not --locked: the CLI's own lockfile pins a crate version the registry lacks.
  cargo install wasm-bindgen-cli --version "=$WASM_BINDGEN_VERSION" --no-default-features
fi

step "Chromium (end-to-end tests)"
if [ -x /usr/bin/chromium ]; then
  echo "already installed"
else
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y chromium chromium-driver
fi

step "npm packages"
# npm ci wipes node_modules; skip it when the installed tree already matches
# the lockfile (npm writes its own copy of the lock inside node_modules).
if [ -f node_modules/.package-lock.json ] &&
  [ node_modules/.package-lock.json -nt package-lock.json ] &&
  [ -x node_modules/.bin/vite ]; then
  echo "already installed"
else
  PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund
fi
