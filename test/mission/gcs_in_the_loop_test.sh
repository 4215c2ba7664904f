#!/usr/bin/env bash
# ctest mission.gcs_in_the_loop (label integration): the operator's palace_gcs in the loop of a
# simulated mission at approve_all, in separate processes on udpm:// inside a network namespace
# with nothing but loopback — palace_sim (lock-step), palace_mission (--key: signed messages
# only) and palace_gcs, which watches the mission's status and approves each decision it is
# asked (step 1's nominal point, the chosen site, step 7's switch to vision). No approval
# timeout: without the three signed approvals the mission would wait over the nominal point.
#
#   gcs_in_the_loop_test.sh TOOLS_DIR MISSION_FILE WORK_DIR
set -euo pipefail
bin=$1 mission=$2 work=$3

if [[ -z "${PALACE_GCS_TEST_NS:-}" ]]; then
  export PALACE_GCS_TEST_NS=1
  exec unshare -n bash -c \
    'ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec "$0" "$@"' "$0" "$@"
fi
if ip -o link show | grep -v ': lo:' | grep -q 'state UP'; then
  echo "gcs test: an interface besides loopback is up; refusing to publish" >&2
  exit 1
fi
rm -rf "$work"
mkdir -p "$work"
sed -e 's/^autonomy: .*/autonomy: approve_all/' -e 's/^approval_timeout_s: .*/approval_timeout_s: 0/' \
  "$mission" > "$work/mission.yaml"
grep -q '^autonomy: approve_all' "$work/mission.yaml"
grep -q '^approval_timeout_s: 0' "$work/mission.yaml"
"$bin/palace_gcs" keygen "$work/op.key"
url='udpm://239.255.76.67:7667?ttl=0'

"$bin/palace_sim" --lcm "$url" --lockstep --clients 1 --image-size 320x240 --seed 1 \
  --until-landed --duration 900 --summary "$work/sim.json" -q &
sim=$!
"$bin/palace_mission" --lcm "$url" --lockstep --mission "$work/mission.yaml" \
  --key "$work/op.key" --wall-timeout 300 > "$work/mission.json" 2> "$work/mission.err" &
mission=$!
trap 'kill $sim $mission 2> /dev/null || true' EXIT

# The operator: each review step (1, 5, 7) approved once, as its status shows it.
approved=""
while kill -0 "$mission" 2> /dev/null; do
  status=$("$bin/palace_gcs" status --lcm "$url" --json --timeout 2 2> /dev/null || true)
  step=$(grep -o '"text": *"review step [0-9]*' <<< "$status" | grep -o '[0-9]*$' || true)
  if [[ -n $step && " $approved " != *" $step "* ]]; then
    "$bin/palace_gcs" approve --lcm "$url" --key "$work/op.key" --timeout 5
    approved="$approved $step"
    echo "gcs test: approved the review of step $step"
  fi
done
status=0
wait "$mission" || status=$?
wait "$sim" || true
trap - EXIT
cat "$work/mission.json"
if [[ $status -ne 0 ]]; then
  echo "gcs test: palace_mission exited $status" >&2
  tail -20 "$work/mission.err" >&2
  exit 1
fi
grep -q '"landed":true' "$work/mission.json" || { echo "gcs test: not landed" >&2; exit 1; }
[[ $approved == " 1 5 7" ]] || { echo "gcs test: approved steps '$approved', not 1 5 7" >&2; exit 1; }
echo "gcs test: landed after the operator approved steps$approved"
