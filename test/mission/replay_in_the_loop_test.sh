#!/usr/bin/env bash
# ctest mission.replay_in_the_loop (label integration): record → replay → compare on the bus.
# A lock-step flight of the bundled mission in separate processes (palace_sim, palace_mission)
# on udpm:// with lcm-logger recording it (scripts/fly.sh --log), then (1) palace_mission
# --replay on that log and (2) the log played by lcm-logplayer to palace_mission --follow with
# lcm-logger recording the replay (scripts/replay.sh): both must give every output of the
# recorded flight again (docs/logs.md; at half speed: a margin for a slower sanitized build).
# Both scripts run inside their own loopback-only network namespace (unshare -n; needs root).
#
#   replay_in_the_loop_test.sh TOOLS_DIR SCRIPTS_DIR WORK_DIR
set -euo pipefail
bin=$1 scripts=$2 work=$3
export PALACE_TOOLS_DIR=$bin
rm -rf "$work"
mkdir -p "$work"

# lcm-logger on udpm loses a few messages even on an idle machine (the lock-step flight sends
# ~3000 a second; 1–4 of ~25 000 here, and hundreds when busy: ctest runs this test alone,
# RUN_SERIAL). A replay that differs from a log with gaps in its inputs' seq (input_seq_gaps) is
# the logger's loss, not the replay's: that recording is made again, at most 3 times. A replay
# that differs from a complete log fails at once; one that is identical passes, gaps or not.
for attempt in 1 2 3; do
  rm -rf "$work/flight.lcmlog" "$work/fly" "$work/replay"
  bash "$scripts/fly.sh" --lockstep --log "$work/flight.lcmlog" -o "$work/fly" > "$work/fly.out" 2>&1 ||
    { tail -20 "$work/fly.out" >&2; echo "replay test: the recorded flight failed" >&2; exit 1; }
  grep -q '"landed":true' "$work/fly/mission.json" || { echo "replay test: not landed" >&2; exit 1; }
  # (1) In one process, from the file.
  status=0
  "$bin/palace_mission" --replay "$work/flight.lcmlog" -q -o "$work/replay" > /dev/null \
    2> "$work/replay.err" || status=$?
  [[ $status -eq 0 ]] && break
  gaps=$(python3 -c 'import json,sys; print(sum(json.load(open(sys.argv[1]))["input_seq_gaps"].values()))' \
    "$work/replay/replay.json")
  cat "$work/replay.err" >&2
  [[ $gaps -gt 0 ]] || { echo "replay test: a complete log replays differently" >&2; exit 1; }
  echo "replay test: the recording lost $gaps inputs and the replay differs (attempt $attempt)"
  [[ $attempt -lt 3 ]] || { echo "replay test: every recording lost inputs that mattered" >&2; exit 1; }
done
grep -q '"identical": true' "$work/replay/replay.json"

# (2) On the bus, from lcm-logplayer, at half speed. Here udpm can lose an input on its way to
# palace_mission --follow (a difference the comparison cannot tell from a bug) or an output on
# its way to the logger: a differing replay is tried again, at most 3 times, each difference shown.
for attempt in 1 2 3; do
  rm -rf "$work/bus"
  bash "$scripts/replay.sh" "$work/flight.lcmlog" --speed 0.5 -o "$work/bus" > "$work/bus.out" 2>&1 &&
    break
  tail -3 "$work/bus.out" >&2
  echo "replay test: the replay on the bus differs (attempt $attempt)"
  [[ $attempt -lt 3 ]] || { echo "replay test: every replay on the bus differs" >&2; exit 1; }
done
grep -q '"identical": true' "$work/bus/replay.json"
grep -q '"landed":true' "$work/bus/mission.json"
# The comparison saw the mission's estimates and SLAD's answers, not empty logs.
python3 - "$work/bus/replay.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
c = {x["channel"]: x for x in j["channels"]}
assert c["PALACE_POSITION_ESTIMATE"]["recorded"] > 50, c["PALACE_POSITION_ESTIMATE"]
assert c["PALACE_SLAD_RESULT"]["recorded"] >= 1, c["PALACE_SLAD_RESULT"]
for x in j["channels"]:
    assert x["recorded"] == x["replayed"] == x["identical"], x
print("replay test: identical on", len(j["channels"]), "channels;",
      c["PALACE_POSITION_ESTIMATE"]["recorded"], "estimates,",
      c["PALACE_SLAD_RESULT"]["recorded"], "SLAD answers")
PY
