#!/usr/bin/env bash
# The set-up command: installs the Debian packages palace needs, builds it (Release), and runs
# the main job on built-in defaults.
#
# Main job: calibrate a stereo rig end to end —
#   1. render synthetic dot-board stereo images through a known rig (palace_render_board),
#   2. calibrate them (palace_calibrate) and compare the result with the truth,
#   3. calibrate OpenCV's real chessboard pairs in ../shared/data/calib, when present,
#   4. render the bundled parking lot with its ground truth (palace_render → out/render),
#   5. range that stereo pair (palace_stereo → out/stereo),
#   6. find where to land in that range map (palace_slad → out/slad: site.json, the maps of
#      Fig. 2.7 and the left image with an X).
# Outputs land in out/; the report is printed.
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-deps.sh
# A unity build, as scripts/test.sh configures build/release (so the test command that follows
# does not rebuild it).
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_UNITY_BUILD=ON
cmake --build build/release -j "$(nproc)"

bin=build/release/tools
out=out/calibration
mkdir -p "${out}"
echo "=== rendering 20 synthetic dot-board stereo pairs and 8 corner views (${out}/synthetic) ==="
"${bin}/palace_render_board" -o "${out}/synthetic" --board dots:10x7:0.04 --views 20 --seed 1
echo "=== calibrating them ==="
"${bin}/palace_calibrate" --board dots:10x7:0.04 --left "${out}/synthetic/left_*.png" \
  --right "${out}/synthetic/right_*.png" -o "${out}/synthetic_result" --quiet
echo "truth:"
"${bin}/palace_cmod" info "${out}/synthetic/truth_left.cahvor" | sed -n '3,4p'
echo "calibrated:"
"${bin}/palace_cmod" info "${out}/synthetic_result/left.cahvor" | sed -n '3,4p'

if [ -d ../shared/data/calib ]; then
  echo "=== calibrating OpenCV's 13 real chessboard pairs (../shared/data/calib) ==="
  "${bin}/palace_calibrate" --board chess:9x6:0.025 --left '../shared/data/calib/left*.jpg' \
    --right '../shared/data/calib/right*.jpg' -o "${out}/opencv_chessboard" --quiet
fi
echo "=== rendering the bundled parking lot through the default stereo rig (out/render) ==="
"${bin}/palace_render" -o out/render > /dev/null
echo "left.png, right.png, range.pfm, truth.json and preview.png are in out/render/"
echo "=== stereo ranging of that pair (out/stereo) ==="
"${bin}/palace_stereo" --left out/render/left.png --right out/render/right.png \
  --left-model out/render/left.cahvor --right-model out/render/right.cahvor -o out/stereo \
  | grep -E '"(density|total_ms)"'
echo "disparity.png, range.pfm, range.ply and left_rect.cahvor are in out/stereo/"
echo "=== safe landing area determination on that range map (out/slad) ==="
# The attitude and camera pitch the pair was rendered at, from its truth.json.
field() { grep -o "\"$1\": *[-0-9.e+]*" out/render/truth.json | head -1 | sed 's/.*: *//'; }
"${bin}/palace_slad" --range out/stereo/range.pfm --model out/stereo/left_rect.cahvor \
  --attitude "$(field roll_deg),$(field pitch_deg),$(field yaw_deg)" \
  --camera-pitch "$(field camera_pitch_deg)" -o out/slad | grep -E '"(found|pixel|reason)"' -A2
echo "site.json, slad_maps.png (Fig. 2.7) and left_site.png (the X) are in out/slad/"
echo "=== a whole simulated mission on the bundled lot, in lock-step (out/mission) ==="
"${bin}/palace_mission" --simulate -o out/mission -q | grep -E '"(landed|touchdown_error_m|end_s)"'
echo "mission_report.json and mission_report.png (ground track, SLAD pictures, height and"
echo "estimate error) are in out/mission/; docs/mission.md"
echo "=== done: models, report.json and residuals.png under ${out}/ ==="
