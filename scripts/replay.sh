#!/usr/bin/env bash
# A recorded lock-step mission played back by lcm-logplayer to palace_mission --follow, in a
# private network namespace with only loopback (no multicast can leave the machine), with
# lcm-logger recording the replay's outputs, and the two logs' outputs compared channel by
# channel (palace_mission --replay LOG --replayed FILE; docs/logs.md). palace_mission --replay LOG does the same in one process,
# without the network; this is the path a flight computer's own bus takes. Builds nothing.
#
#   scripts/replay.sh LOG [--mission FILE] [--speed S] [-o DIR]
#     LOG          an LCM log of a lock-step mission (scripts/fly.sh --lockstep --log, or
#                  palace_mission --simulate --log)
#     --mission F  the recorded mission's file (default the bundled one)
#     --speed S    lcm-logplayer's speed (default 1: the recorded pace, SLAD's pauses included)
#     -o DIR       the replay's outputs (replay.lcmlog), palace_mission's result
#                  (mission.json) and the comparison (replay.json) (default out/replay)
# Exit status: 0 when every output channel is the same as recorded. Needs root (unshare -n).
set -euo pipefail
cd "$(dirname "$0")/.."

bin=${PALACE_TOOLS_DIR:-build/release/tools}  # the tools of another build: PALACE_TOOLS_DIR
mission=data/missions/parking_lot.yaml
speed=1
out=out/replay
log=""
while [[ $# -gt 0 ]]; do
  case $1 in
    --mission) mission=$2; shift 2 ;;
    --speed) speed=$2; shift 2 ;;
    -o) out=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    -*) echo "replay.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
    *) [[ -z $log ]] || { echo "replay.sh: one LOG only" >&2; exit 2; }; log=$1; shift ;;
  esac
done
[[ -n $log ]] || { echo "replay.sh: give the LOG to replay (try --help)" >&2; exit 2; }
[[ -f $log ]] || { echo "replay.sh: $log: no such log file" >&2; exit 2; }
[[ -x $bin/palace_mission ]] || { echo "replay.sh: $bin/palace_mission is not built" >&2; exit 2; }
for tool in lcm-logger lcm-logplayer; do
  command -v $tool > /dev/null || { echo "replay.sh: $tool not found (liblcm-bin)" >&2; exit 2; }
done
mkdir -p "$out"
rm -f "$out/replay.lcmlog"
url='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304'
# The mission's inputs (mission_node.hpp's kMissionInputChannels) and palace_sim's steps; its
# outputs, recorded from the replay.
inputs='PALACE_(DYNAMIC_STATE|LASER_RANGE|STEREO_IMAGES|WAYPOINT_ACHIEVED|VEHICLE_STATUS|MISSION_COMMAND|MISSION_WAYPOINTS|AUTONOMY_LEVEL|HEADING_FUZZY_SET|SIM_STEP)'
outputs=(PALACE_VEHICLE_WAYPOINT PALACE_VEHICLE_COMMAND PALACE_CAMERA_CONTROL PALACE_NAV_SOURCE
  PALACE_HEADING_FUZZY PALACE_POSITION_ESTIMATE PALACE_SLAD_RESULT PALACE_TRACKER_STATUS
  PALACE_MISSION_STATUS)
outputs_regex="($(IFS='|'; echo "${outputs[*]}"))"
unshare -n bash -c '
  set -euo pipefail
  ip link set lo up && ip route add 224.0.0.0/4 dev lo
  bin=$1 url=$2 mission=$3 speed=$4 out=$5 log=$6 inputs=$7 outputs=$8
  lcm-logger -q --lcm-url="$url" --channel="$outputs" "$out/replay.lcmlog" > /dev/null &
  logger=$!
  "$bin/palace_mission" --lcm "$url" --follow --mission "$mission" -q > "$out/mission.json" &
  mission=$!
  sleep 0.5
  lcm-logplayer --lcm-url="$url" --regexp="^$inputs\$" --speed="$speed" "$log"
  # The mission ends at touchdown or abort; a log that ends before it, a moment later.
  for _ in $(seq 50); do kill -0 "$mission" 2> /dev/null || break; sleep 0.1; done
  kill "$mission" 2> /dev/null || true
  wait "$mission" || true
  sleep 0.3
  kill -INT "$logger" && wait "$logger" || true
' replay "$(realpath "$bin")" "$url" "$mission" "$speed" "$out" "$(realpath "$log")" "$inputs" \
  "$outputs_regex"
cat "$out/mission.json"
"$bin/palace_mission" --replay "$log" --replayed "$out/replay.lcmlog" --mission "$mission" -q \
  -o "$out"
