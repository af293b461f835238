#!/usr/bin/env bash
# Installs what the browser build and its tests need and a fresh Debian 12 machine lacks; does
# nothing (quietly) when everything is there. Safe to run again and from any directory.
#
#   scripts/setup.sh                 everything: WASM toolchain, npm packages, Chromium for tests
#   scripts/setup.sh --build-only    only what building the site needs (no Chromium)
#
# - Rust for wasm32: an installed target (`rustup target add wasm32-unknown-unknown`) is used
#   when present. Otherwise Debian's rustc-web (1.96, std built from source with -Zbuild-std)
#   is installed and linked as the rustup toolchain `debian`; for the tests also its clippy
#   (rust-web-clippy), which `web-build clippy` runs for wasm32.
# - npm packages of tests/web (package-lock.json): playwright-core (drives the system Chromium;
#   no browser download) and binaryen@132 (wasm-opt).
# - For the tests: chromium, chromium-driver, xvfb, mesa-vulkan-drivers (SwiftShader / lavapipe).
# apt-get runs as root (directly or through sudo), `apt-get update` at most once.
set -euo pipefail
cd "$(dirname "$0")/.."

build_only=0
for a in "$@"; do
  case "$a" in
    --build-only) build_only=1 ;;
    -h | --help)
      sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'
      exit 0
      ;;
    *)
      echo "setup.sh: unknown argument '$a' (use --build-only or nothing)" >&2
      exit 2
      ;;
  esac
done

say() { printf 'setup: %s\n' "$*"; }

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q 'install ok installed'; }

apt_updated=0
apt_install() {
  # apt_install PKG… : installs the packages that are missing.
  local missing=()
  local p
  for p in "$@"; do
    installed "$p" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if ! command -v apt-get >/dev/null 2>&1; then
    echo "setup: missing ${missing[*]}, and this is not a Debian/Ubuntu machine: install them by hand" >&2
    exit 1
  fi
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then
      sudo=(sudo)
    else
      echo "setup: need root to install ${missing[*]}: run as root, or: apt-get install -y ${missing[*]}" >&2
      exit 1
    fi
  fi
  say "installing ${missing[*]}"
  if [ $apt_updated -eq 0 ]; then
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    apt_updated=1
  fi
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
}

# --- Rust for wasm32 ---------------------------------------------------------------------------
has_wasm_target=0
if command -v rustup >/dev/null 2>&1; then
  if rustup target list --installed 2>/dev/null | grep -qx 'wasm32-unknown-unknown'; then
    has_wasm_target=1
  fi
elif command -v rustc >/dev/null 2>&1; then
  sysroot=$(rustc --print sysroot 2>/dev/null || true)
  [ -n "$sysroot" ] && [ -d "$sysroot/lib/rustlib/wasm32-unknown-unknown" ] && has_wasm_target=1
fi
if [ $has_wasm_target -eq 0 ]; then
  apt_install rustc-web cargo-web rust-web-src rust-web-llvm lld-22
  if [ $build_only -eq 0 ]; then
    apt_install rust-web-clippy
  fi
  if command -v rustup >/dev/null 2>&1; then
    if ! rustup toolchain list 2>/dev/null | awk '{print $1}' | grep -qx debian; then
      say "linking Debian's Rust (/usr) as the rustup toolchain 'debian'"
      rustup toolchain link debian /usr
    fi
  fi
fi

# --- Node.js and the npm packages --------------------------------------------------------------
if ! command -v node >/dev/null 2>&1; then
  apt_install nodejs
fi
if ! command -v npm >/dev/null 2>&1; then
  apt_install npm
fi
# playwright-core 1.66 needs Node.js 20 (Debian 12's own nodejs is 18: enough for wasm-opt only).
node_major=$(node -p 'process.versions.node.split(".")[0]')
need_major=20
[ $build_only -eq 1 ] && need_major=18
if [ "$node_major" -lt "$need_major" ]; then
  echo "setup: Node.js $(node --version) is too old (need $need_major or newer, e.g. from nodesource)" >&2
  exit 1
fi
lock=tests/web/package-lock.json
stamp=tests/web/node_modules/.setup-stamp
want=$(sha256sum "$lock" tests/web/package.json | sha256sum | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ] \
  || [ ! -e tests/web/node_modules/binaryen/bin/wasm-opt ] \
  || [ ! -e tests/web/node_modules/playwright-core/package.json ]; then
  say "npm ci in tests/web"
  (cd tests/web && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  echo "$want" >"$stamp"
fi

# --- Browser for the tests ---------------------------------------------------------------------
if [ $build_only -eq 0 ]; then
  apt_install chromium chromium-driver xvfb mesa-vulkan-drivers fonts-dejavu-core
fi
exit 0
