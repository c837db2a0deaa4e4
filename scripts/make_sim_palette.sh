#!/usr/bin/env bash
# Regenerates config/glove/sim_palette.yaml (the palette the glove demo/eval use on sim:glove)
# with `handsight calibrate palette`, the way a user calibrates a real glove (seed 000 §3.4),
# only with the boxes placed from the simulator's truth. Two short clips (lighting drift on):
# the default rotation set, and the back of the open hand (the only view of the orange patch).
#  1. colours are created in the simulator's palette order (sim/glove.hpp default_glove_palette:
#     red green blue yellow magenta cyan orange purple) from each colour's largest patch, so the
#     colour indices match the simulator's truth and the pose library;
#  2. a 3x3 box at the centroid of every clearly visible patch (>= MIN_PIXELS) of every STRIDE-th
#     frame is merged into its colour (--merge: several white balances / exposures).
#   scripts/make_sim_palette.sh [build/handsight] [out.yaml]
set -euo pipefail
H=${1:-build/handsight}
OUT=${2:-config/glove/sim_palette.yaml}
FRAMES=${FRAMES:-24}
SEED=${SEED:-7}
MIN_PIXELS=${MIN_PIXELS:-250}
SIGMAS=${SIGMAS:-3}
STRIDE=${STRIDE:-2}
ORDER="red green blue yellow magenta cyan orange purple"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$H" sim glove --frames "$FRAMES" --seed "$SEED" --set rotations=default --out "$tmp/a" >/dev/null
"$H" sim glove --frames 6 --seed "$SEED" --set pose=open_palm --set rotation=0,180,0 --out "$tmp/b" >/dev/null
rows() {  # dir -> "image name pixels x y" per patch
  jq -r --arg d "$1" '. as $f | .hand.patches[] | select(.pixels > 0) |
     [($d + "/frame_" + ($f.frame | tostring | ("000000" + .)[-6:]) + ".png"), .name, .pixels,
      (.centroid[0] | round), (.centroid[1] | round), $f.frame] | @tsv' "$1/truth.jsonl"
}
{ rows "$tmp/a"; rows "$tmp/b"; } > "$tmp/patches.tsv"
calibrate() {  # image name x y [--merge]
  "$H" calibrate palette --image "$1" --box "$(($3 - 1)),$(($4 - 1)),3,3" --name "$2" --palette "$tmp/p.yaml" \
    --hue-sigmas "$SIGMAS" ${5:-} >/dev/null 2>"$tmp/err" || { echo "skipped $1 $2: $(cat "$tmp/err")" >&2; return 1; }
}
for name in $ORDER; do
  best=$(awk -F'\t' -v n="$name" '$2 == n' "$tmp/patches.tsv" | sort -t$'\t' -k3,3nr | head -1)
  [ -n "$best" ] || { echo "no visible '$name' patch in the clips" >&2; exit 1; }
  IFS=$'\t' read -r img nm px x y fr <<< "$best"
  calibrate "$img" "$nm" "$x" "$y" || { echo "cannot calibrate '$name'" >&2; exit 1; }
done
n=0
while IFS=$'\t' read -r img nm px x y fr; do
  [ "$px" -ge "$MIN_PIXELS" ] && [ $((fr % STRIDE)) -eq 0 ] || continue
  calibrate "$img" "$nm" "$x" "$y" --merge && n=$((n + 1)) || true
done < "$tmp/patches.tsv"
{
  echo "%YAML:1.0"
  echo "# Glove palette for sim:glove, made by scripts/make_sim_palette.sh (8 + $n merged boxes; clips of"
  echo "# $FRAMES + 6 frames, seed $SEED, MIN_PIXELS=$MIN_PIXELS, STRIDE=$STRIDE, hue_sigmas=$SIGMAS) with"
  echo "# 'handsight calibrate palette [--merge]'. Colour order = the simulator's palette order."
  echo "# Used by 'handsight run glove' / 'eval glove' / 'bench glove' (kDefaultGlovePalette)."
  tail -n +2 "$tmp/p.yaml"
} > "$OUT.new"
mv "$OUT.new" "$OUT"
echo "wrote $OUT (8 colours + $n merged boxes)"
