#!/usr/bin/env bash
# Runs every test of the project: formatting, lints, native unit and behaviour tests (release
# mode: the reproduction tests simulate many 20-s walks), the WASM build, its size budget and a
# wasm32 clippy pass, its Node.js smoke test, the desktop tuner under Xvfb, and the browser tests
# in headless Chromium; the Python package with pytest (scripts/test-python.sh).
# Installs what a fresh machine lacks.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh

step() { printf '\n==> %s\n' "$*"; }

# Variables the tests read that would narrow what runs (BIPED_PRESET_CASES=0 runs no random
# preset, BIPED_BACKENDS=webgl2 drops WebGPU), change which cases run (BIPED_PRESET_SEED), or
# point the tests at another build than the one this script makes (BIPED_BIN, BIPED_DIST,
# BIPED_NODE_PKG, WEB_BUILD_BIN), or rewrite what a test checks (BIPED_UPDATE_DTS regenerates
# web/biped-types.d.ts instead of comparing it): a run with any of them set is not the whole
# suite, so it is refused. To run a part alone with them, run that part's command
# (docs/testing.md).
for v in BIPED_PRESET_CASES BIPED_PRESET_SEED BIPED_BACKENDS BIPED_BIN BIPED_DIST BIPED_NODE_PKG WEB_BUILD_BIN BIPED_UPDATE_DTS; do
  if [ -n "${!v:-}" ]; then
    echo "scripts/test.sh: $v is set (${!v}); a full run must not narrow, redirect or rewrite what the tests check: unset it (docs/testing.md runs a part alone)" >&2
    exit 2
  fi
done
# Set by a cluster or a shell, never meant for the tests: a Slurm array task's or a Kubernetes
# Indexed Job's index would make `biped sweep` in the CLI tests run one shard, PROPTEST_* would
# change the property tests' runner, PYTEST_ADDOPTS which Python tests run. Cleared.
for v in $(compgen -e | grep -E '^(SLURM_ARRAY_TASK_(ID|COUNT|MIN|MAX|STEP)|JOB_COMPLETION_INDEX|PROPTEST_.*|PYTEST_ADDOPTS)$' || true); do
  echo "scripts/test.sh: clearing $v"
  unset "$v"
done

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

step "desktop: the native tuner under Xvfb on lavapipe for 5 s: its screenshot, layout() report and a quiet stderr (artifacts/desktop/)"
scripts/desktop-smoke.sh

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

step "web: themes: the system's dark or light, whole; the chosen theme kept across reloads (WebGPU, WebGL2; 1280x800, 390x844)"
(cd tests/web && node --test --test-concurrency=1 theme.test.mjs)

step "web: robustness map in Web Workers (WebGPU, WebGL2)"
(cd tests/web && node --test --test-concurrency=1 map.test.mjs)

step "web: push test and live return map (WebGPU, WebGL2)"
(cd tests/web && node --test --test-concurrency=1 analysis.test.mjs)

step "web: auto-tune in the page: a search in the workers, the CLI's evaluations, Adopt, Stop/Resume (WebGPU, WebGL2)"
(cd tests/web && node --test --test-concurrency=1 tune.test.mjs)

step "web: Record: a WebM video of the canvas (WebGPU, WebGL2)"
(cd tests/web && node --test --test-concurrency=1 record.test.mjs)
