#!/usr/bin/env bash
# The desktop tuner as a user starts it, in a virtual X server (Xvfb) on Mesa's software Vulkan
# (lavapipe), in a session without Wayland or XDG_RUNTIME_DIR (as under ssh -X or in CI): it runs
# for 5 s, writes its own screenshot and its layout() and state() reports into artifacts/desktop/
# (src/main.rs, BIPED_SMOKE) and closes; tests/web/desktop.test.mjs then checks them and that it
# printed nothing on stderr.
#
#   scripts/desktop-smoke.sh
#
# Needs Xvfb and mesa-vulkan-drivers (scripts/setup.sh installs them) and Node.js.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh

target_dir=${CARGO_TARGET_DIR:-target}
case "$target_dir" in /*) ;; *) target_dir="$PWD/$target_dir" ;; esac
cargo build --release --locked --bin biped-tuner

out=$PWD/artifacts/desktop
rm -rf "$out"
mkdir -p "$out"
scratch=$(mktemp -d)
xvfb=
cleanup() {
  [ -n "$xvfb" ] && kill "$xvfb" 2>/dev/null || true
  rm -rf "$scratch"
}
trap cleanup EXIT

# A display number of Xvfb's choosing (-displayfd), so parallel runs do not collide.
Xvfb -displayfd 3 -screen 0 1600x1000x24 -nolisten tcp 3>"$scratch/display" 2>"$out/xvfb.log" &
xvfb=$!
for _ in $(seq 100); do
  [ -s "$scratch/display" ] && break
  sleep 0.1
done
if [ ! -s "$scratch/display" ]; then
  echo "desktop-smoke: Xvfb did not start:" >&2
  cat "$out/xvfb.log" >&2
  exit 1
fi
display=":$(head -n 1 "$scratch/display")"

# The preferences and the run library in a folder of their own (not the user's).
mkdir -p "$scratch/data"
status=0
env -u WAYLAND_DISPLAY -u XDG_RUNTIME_DIR DISPLAY="$display" XDG_DATA_HOME="$scratch/data" \
  BIPED_SMOKE="$out" timeout 120 "$target_dir/release/biped-tuner" \
  >"$out/stdout.txt" 2>"$out/stderr.txt" || status=$?
if [ $status -ne 0 ]; then
  echo "desktop-smoke: biped-tuner exited with $status; its stderr:" >&2
  cat "$out/stderr.txt" >&2
  exit 1
fi
(cd tests/web && node --test desktop.test.mjs)
