#!/usr/bin/env bash
# Runs every test of the project: formatting, lints, native unit and behaviour tests (release
# mode: the reproduction tests simulate many 20-s walks), the WASM build, its size budget and a
# wasm32 clippy pass, its Node.js smoke test, and the browser tests in headless Chromium; the
# Python package with pytest (scripts/test-python.sh).
# Installs what a fresh machine lacks.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh

step() { printf '\n==> %s\n' "$*"; }

step "format"
cargo fmt --all -- --check

step "clippy"
cargo clippy --workspace --all-targets --release -- -D warnings

step "native tests"
cargo test --workspace --release -- --skip fault_

step "faults: full disk, closed pipes, SIGKILL + --resume, tampered shards, slow clients (docs/reliability.md)"
cargo test --workspace --release -- fault_

step "engine: biped sweep shards as Ray tasks on a local cluster, merged = single process"
scripts/test-engine.sh

step "python: pip install ./python (maturin) and pytest (hashes and trace.csv as the CLI's, errors, Gymnasium check_env, the MJCF in MuJoCo)"
scripts/test-python.sh

step "web: setup (WASM toolchain, npm packages, Chromium; quiet when present)"
scripts/setup.sh

step "web: native CLI (reference hashes and trace.csv)"
cargo build --release --locked --bin biped

step "web: build the site (wasm32, wasm-bindgen, wasm-opt, .br/.gz) into dist/"
SKIP_SETUP=1 scripts/build-web.sh

target_dir=${CARGO_TARGET_DIR:-target}
case "$target_dir" in /*) ;; *) target_dir="$PWD/$target_dir" ;; esac
web_build="$target_dir/release/web-build"

step "web: bundle-size budget (tools/web-build/budget.toml)"
"$web_build" check-size

step "web: clippy for wasm32 (the build's toolchain, scripts/clippy_wasm/clippy.toml)"
"$web_build" clippy

step "web: Node.js smoke test of the WASM core (same hashes as native)"
(cd tests/web && node --test node-smoke.test.mjs)

step "web: type-check web/main.js and the browser tests against web/biped.d.ts (tsc)"
(cd tests/web && npx --no-install tsc -p .)

step "web: browser tests (headless Chromium: WebGPU, WebGL2, error pages)"
(cd tests/web && node --test --test-concurrency=1 browser.test.mjs tuner.test.mjs)

step "web: the tuning loop: edits, drags, A/B windows, layout, banners, run library, renderer (WebGPU, WebGL2)"
(cd tests/web && node --test --test-concurrency=1 loop.test.mjs)

step "web: robustness map in Web Workers (WebGPU, WebGL2)"
(cd tests/web && node --test --test-concurrency=1 map.test.mjs)

step "web: push test and live return map (WebGPU, WebGL2)"
(cd tests/web && node --test --test-concurrency=1 analysis.test.mjs)
