#!/usr/bin/env bash
# The Python package's tests: makes (once) a venv in the cargo target folder with the test
# requirements from PyPI (python/requirements-test.txt: maturin, numpy, pandas, gymnasium,
# mujoco, pytest), installs ./python into it with pip (maturin is the PEP 517 backend; it builds
# the extension in release mode into the same target folder, so a rebuild is incremental),
# builds the CLI the tests compare with, and runs pytest. Idempotent; quiet when everything is
# there.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh

target_dir=${CARGO_TARGET_DIR:-target}
case "$target_dir" in /*) ;; *) target_dir="$PWD/$target_dir" ;; esac
venv="$target_dir/python-venv"
req=python/requirements-test.txt
stamp="$venv/requirements-test.txt"

if ! command -v python3 >/dev/null 2>&1 || ! python3 -c 'import ensurepip, venv' >/dev/null 2>&1; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "test-python: need python3 with venv (apt-get install python3 python3-venv)" >&2
    exit 1
  fi
  echo "test-python: installing python3-venv"
  DEBIAN_FRONTEND=noninteractive apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends python3 python3-venv >/dev/null
fi
if ! cmp -s "$req" "$stamp" \
  || ! "$venv/bin/python" -c 'import numpy, pandas, gymnasium, mujoco, pytest, maturin' >/dev/null 2>&1; then
  echo "test-python: making $venv ($(grep -v '^#' "$req" | tr '\n' ' '))"
  rm -rf "$venv"
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check -r "$req"
  cp "$req" "$stamp"
fi
# The venv's maturin builds the wheel (no isolated build environment to download each time).
export PATH="$venv/bin:$PATH"
"$venv/bin/pip" install -q --disable-pip-version-check --no-build-isolation --no-deps --force-reinstall ./python
cargo build --release --locked --bin biped --quiet
BIPED_CLI="$target_dir/release/biped" exec "$venv/bin/pytest" -q -rs -p no:cacheprovider python/tests
