#!/usr/bin/env bash
# The cluster-engine test of `biped sweep`: makes (once) a Python venv with Ray from PyPI in the
# cargo target folder, builds the CLI, and runs tests/engine/ray_sweep.py, which starts a local
# Ray cluster, runs a sweep's shards as Ray tasks, merges them and compares with a
# single-process sweep byte for byte; then tests/engine/ray_tune.py, which drives an auto-tune
# through its state file with each generation's candidates as Ray tasks and compares its files
# with the single-process tune's. Idempotent; quiet when everything is there.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh

RAY_VERSION=2.60.0
target_dir=${CARGO_TARGET_DIR:-target}
case "$target_dir" in /*) ;; *) target_dir="$PWD/$target_dir" ;; esac
venv="$target_dir/engine-venv"
py="$venv/bin/python"

if ! command -v python3 >/dev/null 2>&1 || ! python3 -c 'import ensurepip, venv' >/dev/null 2>&1; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "test-engine: need python3 with venv (apt-get install python3 python3-venv)" >&2
    exit 1
  fi
  echo "test-engine: installing python3-venv"
  DEBIAN_FRONTEND=noninteractive apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends python3 python3-venv >/dev/null
fi
if ! "$py" -c "import ray, yaml, sys; sys.exit(ray.__version__ != '$RAY_VERSION')" >/dev/null 2>&1; then
  echo "test-engine: making $venv with ray==$RAY_VERSION (PyPI)"
  rm -rf "$venv"
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check "ray==$RAY_VERSION" pyyaml
fi
cargo build --release --locked --bin biped --quiet
"$py" tests/engine/ray_sweep.py --biped "$target_dir/release/biped"
exec "$py" tests/engine/ray_tune.py --biped "$target_dir/release/biped"
