#!/usr/bin/env bash
# The bundled mission in real time, in separate processes on LCM udpm: palace_sim (the lot, the
# vehicle, sensors and cameras at the wall clock) and palace_mission (the mission manager's
# daemon) — inside a private network namespace that has only loopback, so that no multicast
# packet can leave the machine (docs/messages.md, "Network"). Builds nothing: build first
# (scripts/setup.sh does). docs/mission.md.
#
#   scripts/fly.sh [--lockstep] [--mission FILE] [--seed N] [--log FILE] [-o DIR]
#     --lockstep   palace_sim waits for palace_mission's answer at every step (faster than real
#                  time, the same to the bit as palace_mission --simulate's flight)
#     --log FILE   lcm-logger records the whole bus to FILE (an LCM log; a lock-step flight
#                  replays with palace_mission --replay FILE, docs/logs.md)
#     -o DIR       palace_sim's summary and truth log, palace_mission's result (default out/fly)
# Needs root (unshare -n) and iproute2's ip.
set -euo pipefail
cd "$(dirname "$0")/.."

bin=${PALACE_TOOLS_DIR:-build/release/tools}  # the tools of another build: PALACE_TOOLS_DIR
pacing=--realtime
mission=data/missions/parking_lot.yaml
seed=1
out=out/fly
log=""
while [[ $# -gt 0 ]]; do
  case $1 in
    --lockstep) pacing=--lockstep; shift ;;
    --mission) mission=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --log) log=$2; shift 2 ;;
    -o) out=$2; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "fly.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
done
for tool in palace_sim palace_mission; do
  [[ -x $bin/$tool ]] || { echo "fly.sh: $bin/$tool is not built" >&2; exit 2; }
done
mkdir -p "$out"
if [[ -n $log ]]; then
  command -v lcm-logger > /dev/null || { echo "fly.sh: lcm-logger not found (liblcm-bin)" >&2; exit 2; }
  [[ -e $log ]] && { echo "fly.sh: $log exists; a log is never overwritten" >&2; exit 2; }
  mkdir -p "$(dirname "$log")"
  log=$(realpath "$log")
fi
url='udpm://239.255.76.67:7667?ttl=0'
# Inside the namespace: loopback up with the multicast route, the simulator in the background,
# the mission manager in the foreground; the simulator ends at touchdown.
exec unshare -n bash -c '
  set -euo pipefail
  ip link set lo up && ip route add 224.0.0.0/4 dev lo
  bin=$1 url=$2 pacing=$3 mission=$4 seed=$5 out=$6 log=$7
  logger=""
  if [[ -n $log ]]; then
    # The logger first, so that it hears the first message; flushed and closed at the end.
    lcm-logger -q --lcm-url="$url&recv_buf_size=4194304" "$log" &
    logger=$!
    sleep 0.5
  fi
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
  if [[ -n $logger ]]; then
    sleep 0.5
    kill -INT "$logger" && wait "$logger" || true
  fi
  cat "$out/mission.json"
  exit "$status"
' fly "$(realpath "$bin")" "$url" "$pacing" "$mission" "$seed" "$out" "$log"
