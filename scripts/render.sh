#!/usr/bin/env bash
# scripts/render.sh SCENE.toml -o OUT.png [vkshade render flags]: installs what is missing,
# builds vkshade (release) and renders. Paths are relative to where you run it.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/scripts/setup.sh"
(cd "$root" && cargo build --release --quiet)
exec "$root/target/release/vkshade" render "$@"
