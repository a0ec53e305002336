#!/usr/bin/env bash
# Installs what CWI Lab needs to build and test, and only what is missing or at the wrong version:
#   scripts/setup.sh serve   wasm target, trunk, wasm-bindgen-cli, npm packages (wasm-opt)
#   scripts/setup.sh test    the same plus Debian's chromium and chromedriver for the browser tests
# Every tool comes from a package registry (crates.io, npm, Debian); nothing is downloaded at run time.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-test}
export PATH="$HOME/.cargo/bin:$PATH"

TRUNK_VERSION=0.21.14 # the newest trunk needs a newer rustc than this machine's 1.95
# wasm-bindgen-cli must be exactly the wasm-bindgen in Cargo.lock, or Trunk tries to download its own.
WASM_BINDGEN_VERSION=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
# Release settings that build these tools about twice as fast; the binaries work the same.
fast_install=(env CARGO_PROFILE_RELEASE_LTO=false CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16)

say() { echo "setup: $*"; }

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  say "adding the wasm32-unknown-unknown target"
  rustup target add wasm32-unknown-unknown
fi

if [ "$(trunk --version 2>/dev/null)" != "trunk $TRUNK_VERSION" ]; then
  say "installing trunk $TRUNK_VERSION (about 9 minutes on 2 cores, once)"
  # --locked: trunk's own lock file; newer lightningcss releases no longer compile with it.
  "${fast_install[@]}" cargo install trunk --version "$TRUNK_VERSION" --locked --force
fi

if [ "$(wasm-bindgen --version 2>/dev/null)" != "wasm-bindgen $WASM_BINDGEN_VERSION" ]; then
  say "installing wasm-bindgen-cli $WASM_BINDGEN_VERSION (about 4 minutes, once)"
  # Not --locked: one of its locked dependencies is missing from the registry mirror.
  "${fast_install[@]}" cargo install wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION" --force
fi

# playwright-core (drives Debian's chromium; downloads no browser) and binaryen's wasm-opt 132.
if [ ! -x tests/e2e/node_modules/.bin/wasm-opt ] || [ ! -d tests/e2e/node_modules/playwright-core ] ||
  [ tests/e2e/package-lock.json -nt tests/e2e/node_modules/.package-lock.json ]; then
  say "installing the npm packages of tests/e2e"
  npm ci --prefix tests/e2e --no-audit --no-fund
fi

if [ "$mode" = test ]; then
  if ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null; then
    say "installing Debian's chromium and chromedriver"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q chromium chromium-driver
  fi
fi
say "ready ($mode): trunk $TRUNK_VERSION, wasm-bindgen $WASM_BINDGEN_VERSION"
