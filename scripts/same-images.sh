#!/usr/bin/env bash
# scripts/same-images.sh [REV]: renders every shipped and test scene with vkshade built from
# REV (default: HEAD) and from the working tree, each with flat, Gouraud and Phong shading,
# Phong and Blinn specular, and the uber pipeline, into 32-bit float EXR, and fails unless
# every pair of images is byte-identical. Run it around any restructuring: a change that should
# not alter an image is shown not to. The gallery (48-pixel tiles) is compared too.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/scripts/setup.sh"
rev="${1:-HEAD}"
work="$(mktemp -d)"
trap 'git -C "$root" worktree remove --force "$work/old" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT

git -C "$root" worktree add --detach "$work/old" "$rev" >/dev/null
target="${CARGO_TARGET_DIR:-$root/target}"
(cd "$work/old" && CARGO_TARGET_DIR="$target/same-images-old" cargo build --release --quiet)
(cd "$root" && cargo build --release --quiet)
old="$target/same-images-old/release/vkshade"
new="$target/release/vkshade"

scenes=("$root"/assets/*.toml "$root"/tests/mtl/scene.toml)
failed=0
count=0
rendered=0
for scene in "${scenes[@]}"; do
  name="$(basename "$scene" .toml)"
  # A scene added since REV has nothing to compare with.
  if [ ! -e "$work/old/${scene#"$root"/}" ]; then continue; fi
  for flags in "--shading flat" "--shading gouraud" "--shading phong" \
               "--shading phong --specular blinn" "--shading gouraud --specular blinn" \
               "--shading phong --uber" "--shading flat --flat-evaluation fragment"; do
    tag="$name$(echo "$flags" | tr -d ' -')"
    for side in old new; do
      bin="$old"; [ "$side" = new ] && bin="$new"
      (cd "$(dirname "$scene")" && "$bin" render "$scene" -o "$work/$side-$tag.exr" $flags \
        --no-pipeline-cache) 2>"$work/$side-$tag.log" || echo "exit $?" >>"$work/$side-$tag.log"
      # The line per rendered image (newer binaries print one) is not a difference.
      grep -v '^rendered ' "$work/$side-$tag.log" >"$work/$side-$tag.err" || true
    done
    count=$((count + 1))
    if [ -s "$work/new-$tag.exr" ]; then rendered=$((rendered + 1)); fi
    same_image=1
    if [ -e "$work/old-$tag.exr" ] || [ -e "$work/new-$tag.exr" ]; then
      cmp -s "$work/old-$tag.exr" "$work/new-$tag.exr" || same_image=0
    fi
    # A render refused by both (no image) is alike when the messages are.
    if [ "$same_image" -ne 1 ] || ! cmp -s "$work/old-$tag.err" "$work/new-$tag.err"; then
      echo "differs: $name $flags" >&2
      failed=1
    fi
  done
done

for side in old new; do
  bin="$old"; [ "$side" = new ] && bin="$new"
  "$bin" gallery --out "$work/gallery-$side" --tile 48 >/dev/null
done
for image in "$work"/gallery-old/*.png; do
  count=$((count + 1))
  if ! cmp -s "$image" "$work/gallery-new/$(basename "$image")"; then
    echo "differs: gallery $(basename "$image")" >&2
    failed=1
  fi
done

if [ "$failed" -ne 0 ]; then
  echo "same-images: images differ between $rev and the working tree" >&2
  exit 1
fi
echo "same-images: $count images byte-identical between $rev and the working tree ($rendered renders, the rest refused alike, and the gallery's sheets)"
