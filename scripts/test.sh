#!/usr/bin/env bash
# scripts/test.sh: installs what is missing, then formatting, lints, the docs and every test (the
# render tests run on lavapipe under the Vulkan validation layer).
set -euo pipefail
cd "$(dirname "$0")/.."
VKSHADE_SETUP_TESTS=1 source scripts/setup.sh
cargo fmt --check
cargo clippy --all-targets -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --quiet
cargo test
