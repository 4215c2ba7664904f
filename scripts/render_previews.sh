#!/usr/bin/env bash
# Renders the preview images of the bundled scenes that docs/ and the README show:
# docs/images/<scene>.png is what the left camera sees from the scene's first viewpoint, and
# docs/images/parking_lot_truth.png the default scene's preview (left image tinted by the
# safe-landing truth, green safe, red unsafe, beside the right image).
#   scripts/render_previews.sh [build/release]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/release}/tools
out=$(mktemp -d)
trap 'rm -rf "${out}"' EXIT
mkdir -p docs/images
for world in data/worlds/*.yaml; do
  scene=$(basename "${world}" .yaml)
  echo "rendering ${scene}"
  "${bin}/palace_render" --world "${world}" --preview-scale 0.75 -o "${out}/${scene}" \
    > /dev/null 2>&1
  cp "${out}/${scene}/left.png" "docs/images/${scene}.png"
done
cp "${out}/parking_lot/preview.png" docs/images/parking_lot_truth.png
