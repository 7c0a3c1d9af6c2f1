#!/usr/bin/env bash
# examples/cluster/parallel.sh N ARGS...: renders a batch as N shards with GNU parallel, one
# vkshade process per shard, N at a time; ARGS are `vkshade render`'s (a job list or a frame
# range). Each shard skips the outputs that already exist, so running the same line again
# after an interruption renders only what is missing. The exit status is non-zero if any
# shard had a failed image. $VKSHADE names the binary (default: vkshade on PATH).
#
#   examples/cluster/parallel.sh 3 --jobs jobs.jsonl
#   examples/cluster/parallel.sh 8 assets/orbit.toml -o 'frames/orbit_####.png' --frames 0..240
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 N RENDER-ARGS..." >&2
  exit 2
fi
n="$1"
shift
vkshade="${VKSHADE:-vkshade}"
# {} is the shard's index, 0 to N-1; --halt never lets every shard finish.
seq 0 $((n - 1)) | parallel --will-cite --halt never -j "$n" "$vkshade" render "$@" --shard "{}/$n" --quiet
