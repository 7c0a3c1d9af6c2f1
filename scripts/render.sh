#!/usr/bin/env bash
# scripts/render.sh SCENE.toml -o OUT.png [vkshade render flags]: installs what is missing,
# builds vkshade (release) and renders.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
exec cargo run --release --quiet -- render "$@"
