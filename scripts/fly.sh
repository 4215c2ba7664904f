#!/usr/bin/env bash
# The bundled mission in real time, in separate processes on LCM udpm: palace_sim (the lot, the
# vehicle, sensors and cameras at the wall clock) and palace_mission (the mission manager's
# daemon) — inside a private network namespace that has only loopback, so that no multicast
# packet can leave the machine (docs/messages.md, "Network"). Builds nothing: build first
# (scripts/setup.sh does). docs/mission.md.
#
#   scripts/fly.sh [--lockstep] [--mission FILE] [--seed N] [-o DIR]
#     --lockstep   palace_sim waits for palace_mission's answer at every step (faster than real
#                  time, the same to the bit as palace_mission --simulate's flight)
#     -o DIR       palace_sim's summary and truth log, palace_mission's result (default out/fly)
# Needs root (unshare -n) and iproute2's ip.
set -euo pipefail
cd "$(dirname "$0")/.."

bin=build/release/tools
pacing=--realtime
mission=data/missions/parking_lot.yaml
seed=1
out=out/fly
while [[ $# -gt 0 ]]; do
  case $1 in
    --lockstep) pacing=--lockstep; shift ;;
    --mission) mission=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    -o) out=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "fly.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
done
for tool in palace_sim palace_mission; do
  [[ -x $bin/$tool ]] || { echo "fly.sh: $bin/$tool is not built" >&2; exit 2; }
done
mkdir -p "$out"
url='udpm://239.255.76.67:7667?ttl=0'
# Inside the namespace: loopback up with the multicast route, the simulator in the background,
# the mission manager in the foreground; the simulator ends at touchdown.
exec unshare -n bash -c '
  set -euo pipefail
  ip link set lo up && ip route add 224.0.0.0/4 dev lo
  bin=$1 url=$2 pacing=$3 mission=$4 seed=$5 out=$6
  clients=0
  [[ $pacing == --lockstep ]] && clients=1
  "$bin/palace_sim" --lcm "$url" "$pacing" --clients "$clients" --image-size 320x240 \
    --seed "$seed" \
    --until-landed --duration 900 --truth-log "$out/truth.csv" --summary "$out/sim.json" -q &
  sim=$!
  status=0
  "$bin/palace_mission" --lcm "$url" "$pacing" --mission "$mission" > "$out/mission.json" ||
    status=$?
  wait "$sim" || status=$?
  cat "$out/mission.json"
  exit "$status"
' fly "$(realpath "$bin")" "$url" "$pacing" "$mission" "$seed" "$out"
