#!/usr/bin/env bash
# Rebuilds assets/fonts/DejaVuSans-symbols.ttf, the tuner's symbol font (src/app/ui/fonts.rs),
# from assets/fonts/DejaVuSans.ttf: the glyphs of the blocks below that egui's own proportional
# font (Ubuntu-Light) lacks, without hinting or layout tables (egui uses neither), with
# DejaVu's copyright and licence kept in its name table and a name of its own (the Bitstream
# Vera licence allows modified copies under a name without "Bitstream" or "Vera").
#
#   scripts/subset-font.sh        writes the font and prints its size
#
# Needs Python 3 (fontTools from PyPI goes into a venv under the target dir) and the cargo
# registry's copy of epaint_default_fonts (to leave out what Ubuntu-Light has). CI does not run
# this: the font is committed, and `cargo test --release --lib drawn_tests` checks that it covers every
# character the UI draws. Add a block or a character here when that test names one missing.
set -euo pipefail
cd "$(dirname "$0")/.."

# Unicode blocks (and single characters) taken from DejaVu Sans: every symbol the UI draws, with
# room for the next ones of the same kind.
UNICODES=(
  0300-0308 030A 030C      # combining accents: X̄, β̂ in parameter names
  03D0-03D6 03F0-03F6      # Greek symbols: ϑ ϕ ϖ ϰ ϱ ϵ (basic Greek is Ubuntu's)
  1D40 1D62-1D6A 2C7C      # modifier letters: ᵀ ᵢ ⱼ (transposes, indices)
  1E8A-1E8F                # dotted letters: ẋ ẍ ẏ (time derivatives)
  2010-205E                # punctuation: ‖ ′ ″ ‹ ›
  2070-209F                # superscripts and subscripts: ⁻¹ ⁿ ₓ
  2190-21D5                # arrows: ← → ↺ ↶ ↷ ↦ ↔ ⇒ ⇔
  2200-2212 2213-221E 2220-222B 2234-2237 223C-2248 2260-2265 226A-226B
  2282-2287 2295-2299 22A5 22C5 22EE-22F1   # mathematical operators: ∈ ∘ ≠ ≈ ⊕ ⋯
  2308-230B                # floor and ceiling: ⌊ ⌋
  25A0-25D3 25E6           # geometric shapes: ■ □ ▲ ▼ ▶ ◀ ● ◐ ◦
  2600 2605-2606 2610-2612 2630 263C-263E   # ☀ ★ ☐ ☑ ☰ ☾
  2713-2718                # check marks and crosses: ✓ ✔ ✕ ✖ ✗ ✘
)

venv=${CARGO_TARGET_DIR:-target}/fontvenv
if [ ! -x "$venv/bin/pyftsubset" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet 'fonttools>=4.50,<5'
fi
ubuntu=$(find "${CARGO_HOME:-$HOME/.cargo}/registry/src" -path '*epaint_default_fonts-0.37*/fonts/Ubuntu-Light.ttf' | head -n 1)
if [ -z "$ubuntu" ]; then
  echo "subset-font: epaint_default_fonts 0.37 is not in the cargo registry (run cargo fetch)" >&2
  exit 1
fi

out=assets/fonts/DejaVuSans-symbols.ttf
"$venv/bin/python" - "$ubuntu" "$out" "${UNICODES[@]}" <<'PY'
import sys
from fontTools.ttLib import TTFont
from fontTools import subset

ubuntu, out, *spec = sys.argv[1:]
src = 'assets/fonts/DejaVuSans.ttf'
wanted = set()
for part in spec:
    a, _, b = part.partition('-')
    wanted |= set(range(int(a, 16), int(b or a, 16) + 1))
has = set(TTFont(ubuntu).getBestCmap())
dejavu = set(TTFont(src).getBestCmap())
keep = sorted((wanted & dejavu) - has)

opts = subset.Options()
opts.hinting = False
opts.layout_features = []
opts.drop_tables += ['GSUB', 'GPOS', 'GDEF', 'MATH', 'gasp', 'FFTM', 'kern']
opts.name_IDs = [0, 1, 2, 3, 4, 5, 6, 13, 14, 16, 17]  # with the copyright and licence
font = subset.load_font(src, opts)
s = subset.Subsetter(opts)
s.populate(unicodes=keep)
s.subset(font)
name = font['name']
for rec in list(name.names):
    if rec.nameID in (1, 4, 16):
        name.setName('DejaVu Sans biped symbols', rec.nameID, rec.platformID, rec.platEncID, rec.langID)
    elif rec.nameID in (3, 6):
        name.setName('DejaVuSans-BipedSymbols', rec.nameID, rec.platformID, rec.platEncID, rec.langID)
subset.save_font(font, out, opts)
print(f'{out}: {len(keep)} characters')
PY
printf 'subset-font: %s bytes, %s gzip -9\n' "$(stat -c%s "$out")" "$(gzip -9c "$out" | wc -c)"
