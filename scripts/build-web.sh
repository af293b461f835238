#!/usr/bin/env bash
# Builds the browser site into dist/: index.html, web/ (page shell), pkg/biped.js (wasm-bindgen
# --target web glue) and pkg/biped_bg.wasm (wasm-opt -O2), with F.br and F.gz (brotli -q 11,
# gzip -9) beside every compressible file F for servers that send precompressed files. Also
# writes the --target nodejs glue of the same module for the Node.js smoke test
# (<target dir>/wasm/web-node). Prints the sizes and, for release builds, the size budget.
#
#   scripts/build-web.sh               release build into dist/
#   scripts/build-web.sh --dev         debug build, no wasm-opt (faster to build, slow to run)
#   scripts/build-web.sh --out DIR     another folder; other options go to `web-build build`
#
# Runs scripts/setup.sh --build-only first (quiet when nothing is missing; SKIP_SETUP=1 skips).
# The WASM build has its own target folder (target/wasm, or $CARGO_TARGET_DIR/wasm), so it
# neither rebuilds nor locks the native one.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh

release=(--release)
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --dev) release=() ;;
    --release) release=(--release) ;;
    *) args+=("$1") ;;
  esac
  shift
done

if [ "${SKIP_SETUP:-0}" != 1 ]; then
  scripts/setup.sh --build-only
fi

target_dir=${CARGO_TARGET_DIR:-target}
case "$target_dir" in /*) ;; *) target_dir="$PWD/$target_dir" ;; esac

echo "build-web: building the build tool (tools/web-build)"
cargo build --release --locked -p web-build --quiet
tool="$target_dir/release/web-build"

start=$(date +%s)
"$tool" build "${release[@]}" --out "$PWD/dist" ${args[@]+"${args[@]}"}
echo "build-web: done in $(($(date +%s) - start)) s; serve it with scripts/serve.sh"
