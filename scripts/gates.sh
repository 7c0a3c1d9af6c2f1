#!/usr/bin/env bash
# scripts/gates.sh [RUNS]: how often `vkshade bench`'s gates cry wolf and how often they catch
# a slower candidate on this machine. Each run: --against with the binary against itself,
# then against itself made 1.3x slower (VKSHADE_TEST_SLOWDOWN=1.3, the candidate's frames
# only), then --baseline against three bench.csv saved at the start, plain and slowed. Prints one
# line a run with each gate's exit status (0 passed, 1 a point slower) and --against's rounds. docs/results.md has
# the numbers ("The gates, ten runs each").
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
runs="${1:-10}"
(cd "$root" && cargo build --release --quiet -p vkshade-cli) || exit 1
bin="$root/target/release/vkshade"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
sweep=(bench "$root/assets/sphere_phong.toml" --shading flat,phong --specular phong
       --tessellation 16,64 --samples 1 --sizes 128x128 --frames 10 --max-seconds 0.5
       --reference-samples 1)
# Three saved runs, as a CI keeps its last few: the baseline is their highest bound.
bases=()
for b in 1 2 3; do
  env -u VKSHADE_TEST_SLOWDOWN "$bin" "${sweep[@]}" -o "$work/base$b" -q >/dev/null 2>&1 || exit 1
  bases+=(--baseline "$work/base$b/bench.csv")
done
for i in $(seq "$runs"); do
  env -u VKSHADE_TEST_SLOWDOWN "$bin" "${sweep[@]}" --against "$bin" -o "$work/same$i" -q >/dev/null 2>&1; a=$?
  VKSHADE_TEST_SLOWDOWN=1.3 "$bin" "${sweep[@]}" --against "$bin" -o "$work/slow$i" -q >/dev/null 2>&1; b=$?
  env -u VKSHADE_TEST_SLOWDOWN "$bin" "${sweep[@]}" "${bases[@]}" -o "$work/bs$i" -q >/dev/null 2>&1; c=$?
  VKSHADE_TEST_SLOWDOWN=1.3 "$bin" "${sweep[@]}" "${bases[@]}" -o "$work/bslow$i" -q >/dev/null 2>&1; d=$?
  # The rounds --against took (more than --rounds where a point was undecided).
  rounds() { awk -F, 'NR == 2 { print $8 }' "$1/against.csv" 2>/dev/null; }
  echo "run $i: against-same $a ($(rounds "$work/same$i") rounds) against-slowed $b ($(rounds "$work/slow$i") rounds) baseline-same $c baseline-slowed $d"
done
