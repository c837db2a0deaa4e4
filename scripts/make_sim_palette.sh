#!/usr/bin/env bash
# Regenerates config/glove/sim_palette.yaml (the palette the glove demo/eval use on sim:glove)
# with `handsight calibrate palette --samples`, the way a user calibrates a real glove (seed 000
# §3.4: boxes over the patches), only with the boxes placed from the simulator's truth and taken
# over a long clip, so the palette has seen the whole lighting / white-balance drift (the drift's
# periods are 13-37 s; a one-second clip sees one light only and gives hue windows too narrow).
# Two clips, stream seed 7 (never an eval seed): the default rotation set, and the back of the
# open hand (the only view of the orange patch).
#  - a 3x3 box at the centroid of every clearly visible patch (>= MIN_PIXELS) of every
#    STRIDE-th frame; every colour is calibrated from all its boxes pooled, tails trimmed;
#  - colours are listed in the simulator's palette order (sim/glove.hpp default_glove_palette),
#    so the colour indices match the simulator's truth and the pose library.
#   scripts/make_sim_palette.sh [build/handsight] [out.yaml]
set -euo pipefail
H=${1:-build/handsight}
OUT=${2:-config/glove/sim_palette.yaml}
FRAMES=${FRAMES:-1500}
SEED=${SEED:-7}
MIN_PIXELS=${MIN_PIXELS:-250}
SIGMAS=${SIGMAS:-3}
STRIDE=${STRIDE:-15}
ORDER="red green blue yellow magenta cyan orange purple"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$H" sim glove --frames "$FRAMES" --seed "$SEED" --set rotations=default --out "$tmp/a" >/dev/null
"$H" sim glove --frames "$FRAMES" --seed "$SEED" --set pose=open_palm --set rotation=0,180,0 --out "$tmp/b" >/dev/null
rows() {  # dir -> "image name x,y,w,h" per clearly visible patch of every STRIDE-th frame
  jq -r --arg d "$1" --argjson min "$MIN_PIXELS" --argjson stride "$STRIDE" '. as $f | select($f.frame % $stride == 0) |
     .hand.patches[] | select(.pixels >= $min) |
     [($d + "/frame_" + ($f.frame | tostring | ("000000" + .)[-6:]) + ".png"), .name,
      ([(.centroid[0] | round) - 1, (.centroid[1] | round) - 1, 3, 3] | map(tostring) | join(","))] | @tsv' "$1/truth.jsonl"
}
{ rows "$tmp/a"; rows "$tmp/b"; } > "$tmp/all.tsv"
for name in $ORDER; do
  awk -F'\t' -v n="$name" '$2 == n' "$tmp/all.tsv" > "$tmp/one.tsv"
  [ -s "$tmp/one.tsv" ] || { echo "no visible '$name' patch in the clips" >&2; exit 1; }
  cat "$tmp/one.tsv"
done > "$tmp/samples.tsv"
n=$(wc -l < "$tmp/samples.tsv")
"$H" calibrate palette --samples "$tmp/samples.tsv" --palette "$tmp/p.yaml" --hue-sigmas "$SIGMAS"
{
  echo "%YAML:1.0"
  echo "# Glove palette for sim:glove, made by scripts/make_sim_palette.sh ($n boxes pooled: clips of"
  echo "# $FRAMES frames, every ${STRIDE}th, seed $SEED, MIN_PIXELS=$MIN_PIXELS, hue_sigmas=$SIGMAS) with"
  echo "# 'handsight calibrate palette --samples'. Colour order = the simulator's palette order."
  echo "# Used by 'handsight run glove' / 'eval glove' / 'bench glove' (kDefaultGlovePalette)."
  tail -n +2 "$tmp/p.yaml"
} > "$OUT.new"
mv "$OUT.new" "$OUT"
echo "wrote $OUT ($n boxes)"
