#!/usr/bin/env bash
# scripts/bench-batch.sh [ROUNDS]: the batch target of the command line. 100 small scenes
# (256 x 256: the shipped sphere with its colour, light and tessellation varied) rendered by
# one `vkshade render` process, against 100 `vkshade render` processes, alternating the two
# ROUNDS times (default 5) in fresh processes; prints each round and the medians' ratio.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
rounds="${1:-5}"
(cd "$root" && cargo build --release --quiet)
vkshade="${CARGO_TARGET_DIR:-$root/target}/release/vkshade"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/scenes"
for i in $(seq -w 0 99); do
  n=$((10#$i))
  sed -e "s/segments = 32/segments = $((16 + n % 5 * 8))/" \
      -e "s/position = \[2.5, 3.0, 3.0\]/position = [$((n % 7 - 3)).5, 3.0, 3.0]/" \
      -e "s/diffuse = \[0.8, 0.15, 0.1\]/diffuse = [0.$((n % 9 + 1)), 0.15, 0.1]/" \
      -e "s/^width = 512/width = 256/" -e "s/^height = 384/height = 256/" \
      "$root/assets/sphere_phong.toml" > "$work/scenes/s$i.toml"
done
cache="$work/cache"
"$vkshade" render "$work/scenes/s00.toml" -o "$work/warm.png" --pipeline-cache "$cache" --quiet
one=() many=()
for round in $(seq 1 "$rounds"); do
  rm -rf "$work/out" && mkdir -p "$work/out"
  start=$(date +%s%N)
  "$vkshade" render "$work"/scenes/*.toml -o "$work/out/{name}.png" --pipeline-cache "$cache" --quiet
  one+=("$((($(date +%s%N) - start) / 1000000))")
  rm -rf "$work/out" && mkdir -p "$work/out"
  start=$(date +%s%N)
  for scene in "$work"/scenes/*.toml; do
    "$vkshade" render "$scene" -o "$work/out/$(basename "$scene" .toml).png" --pipeline-cache "$cache" --quiet
  done
  many+=("$((($(date +%s%N) - start) / 1000000))")
  echo "round $round: one process ${one[-1]} ms, 100 processes ${many[-1]} ms"
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2 ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2)}'; }
m1=$(median "${one[@]}")
m2=$(median "${many[@]}")
echo "median: one process $m1 ms, 100 processes $m2 ms, ratio $(awk "BEGIN {printf \"%.3f\", $m1 / $m2}") (target: at most 0.3)"
