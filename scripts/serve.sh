#!/usr/bin/env bash
# Builds the browser site and serves it on http://127.0.0.1:8080/ (the README's main command).
#
#   scripts/serve.sh                 setup (when something is missing), build, serve on 8080
#   scripts/serve.sh --port 9000     another port (or PORT=9000 scripts/serve.sh)
#   scripts/serve.sh --no-build      serve dist/ as it is
#
# The server (`web-build serve`: axum + tower-http) sends the build's precompressed .br/.gz files
# to browsers that accept them, with Cache-Control: no-cache and ETags, so a rebuilt site is
# picked up on reload. Share links made by the app carry the page's own address, so they work on
# any port.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh

port=${PORT:-8080}
build=1
while [ $# -gt 0 ]; do
  case "$1" in
    --port)
      [ $# -ge 2 ] || { echo "serve.sh: --port needs a number" >&2; exit 2; }
      port=$2
      shift
      ;;
    --port=*) port=${1#--port=} ;;
    --no-build) build=0 ;;
    -h | --help)
      sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'
      exit 0
      ;;
    *)
      echo "serve.sh: unknown argument '$1' (--port N, --no-build)" >&2
      exit 2
      ;;
  esac
  shift
done
case "$port" in
  '' | *[!0-9]*)
    echo "serve.sh: port '$port' is not a number" >&2
    exit 2
    ;;
esac

target_dir=${CARGO_TARGET_DIR:-target}
case "$target_dir" in /*) ;; *) target_dir="$PWD/$target_dir" ;; esac

if [ $build -eq 1 ]; then
  scripts/build-web.sh
else
  cargo build --release --locked -p web-build --quiet
fi
exec "$target_dir/release/web-build" serve --dir "$PWD/dist" --port "$port"
