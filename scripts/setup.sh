#!/usr/bin/env bash
# Installs what vkshade needs and a fresh Debian 12 / Ubuntu 22.04+ machine lacks: the Vulkan
# loader, lavapipe (Vulkan on the CPU), the validation layer, shaderc and glslang's static
# libraries, and a Rust toolchain (through rustup) if there is no cargo. Does nothing when all
# is there. Sourced by render.sh and test.sh so that a fresh rustup is on PATH.
set -euo pipefail

packages=(
  mesa-vulkan-drivers     # lavapipe, Vulkan 1.3 on the CPU
  libvulkan1 libvulkan-dev vulkan-tools
  vulkan-validationlayers # VK_LAYER_KHRONOS_validation, on in the tests
  libshaderc-dev glslang-dev spirv-tools  # build.rs compiles the shaders with them
  fonts-dejavu-core       # text in the benchmark's plot
  parallel                # the cluster example (examples/cluster/parallel.sh), run by the tests
  gcc g++ curl ca-certificates
)
# What only the tests need (scripts/test.sh asks): a private one-node Slurm cluster
# (examples/cluster/slurm-local.sh) runs the job array; Xvfb is the X server the window
# example (examples/window.rs) presents to.
if [ "${VKSHADE_SETUP_TESTS:-}" = 1 ]; then
  packages+=(slurm-wlm munge xvfb)
fi
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if ((${#missing[@]})); then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "setup: installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if ! command -v cargo >/dev/null 2>&1; then
  if [ -x "$HOME/.cargo/bin/cargo" ]; then
    export PATH="$HOME/.cargo/bin:$PATH"
  else
    echo "setup: installing Rust with rustup" >&2
    curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal -c rustfmt,clippy >/dev/null
    export PATH="$HOME/.cargo/bin:$PATH"
  fi
fi
