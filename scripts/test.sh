#!/usr/bin/env bash
# Runs every test of the project: formatting, lints, native unit and behaviour tests (release
# mode: the reproduction tests simulate many 20-s walks), the WASM build and its Node.js smoke
# test, and the browser tests in headless Chromium. Installs what a fresh machine lacks.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh

step() { printf '\n==> %s\n' "$*"; }

step "format"
cargo fmt --all -- --check

step "clippy"
cargo clippy --workspace --all-targets --release -- -D warnings

step "native tests"
cargo test --workspace --release

step "web: setup (WASM toolchain, npm packages, Chromium; quiet when present)"
scripts/setup.sh

step "web: native CLI (reference hashes and trace.csv)"
cargo build --release --locked --bin biped

step "web: build the site (wasm32, wasm-bindgen, wasm-opt) into dist/"
SKIP_SETUP=1 scripts/build-web.sh

step "web: Node.js smoke test of the WASM core (same hashes as native)"
(cd tests/web && node --test node-smoke.test.mjs)

step "web: browser tests (headless Chromium: WebGPU, WebGL2, error pages)"
(cd tests/web && node --test --test-concurrency=1 browser.test.mjs tuner.test.mjs)
