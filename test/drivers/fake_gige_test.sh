#!/usr/bin/env bash
# ctest drivers.fake_gige_stereo (label integration): palace_camera end to end against two of
# Aravis's simulated GigE Vision cameras (arv-fake-gv-camera-0.8 on 127.0.0.1 and 127.0.0.2,
# inside a network namespace with nothing but loopback, so that GigE Vision discovery
# broadcasts and GVSP never leave this machine): both opened, software-triggered at 20 Hz,
# 320×240 Mono8, ≥ 300 pairs published to a file:// LCM log; the right camera's process killed
# mid-run and started again 2 s later, which palace_camera must detect and reconnect. Then the
# counts (≥ 300 pairs, the loss and the reconnect counted, no pair with an incomplete frame
# published) and the log read back: exactly the pairs counted, each 320×240 gray8 of both
# cameras' serials, seq consecutive, stamps increasing. Then 5 s with both cameras losing 1 %
# of their packets: incomplete frames counted, pairs holding one refused, never published. Last
# a hardware trigger that never comes: no frame in 3 s is a failure (exit 1) that says so.
#
#   fake_gige_test.sh PALACE_CAMERA WORK_DIR
# Re-executes itself inside `unshare -n` first (needs root). Fails, never skips, when the fake
# camera is missing: scripts/install-deps.sh installs aravis-tools.
set -euo pipefail
camera=$1 work=$2

if [[ -z "${PALACE_FAKE_GIGE_TEST_NS:-}" ]]; then
  export PALACE_FAKE_GIGE_TEST_NS=1
  exec unshare -n bash -c 'ip link set lo up && ip addr add 127.0.0.2/8 dev lo && exec "$0" "$@"' \
    "$0" "$@"
fi
if ip -o link show | grep -v ': lo:' | grep -q 'state UP'; then
  echo "fake gige test: an interface besides loopback is up; refusing to start cameras" >&2
  exit 1
fi
for tool in arv-fake-gv-camera-0.8 python3; do
  command -v "$tool" > /dev/null ||
    { echo "fake gige test: $tool not found: run scripts/install-deps.sh" >&2; exit 1; }
done
rm -rf "$work"
mkdir -p "$work"

fake_left="" fake_right="" cam=""
cleanup() { kill $fake_left $fake_right $cam 2> /dev/null || true; }
trap cleanup EXIT
start_right() {
  arv-fake-gv-camera-0.8 -i 127.0.0.2 -s PALACE-R > "$work/fake_right.log" 2>&1 &
  fake_right=$!
}
arv-fake-gv-camera-0.8 -i 127.0.0.1 -s PALACE-L > "$work/fake_left.log" 2>&1 &
fake_left=$!
start_right
sleep 1

"$camera" --backend aravis --left 127.0.0.1 --right 127.0.0.2 \
  --lcm "file://$work/stereo.lcmlog?mode=w" --width 320 --height 240 --rate 20 \
  --trigger software --pairs 300 --duration 50 --stamp-truth realtime \
  --counts "$work/counts.json" > "$work/camera.out" 2> "$work/camera.err" &
cam=$!
sleep 5
kill -KILL "$fake_right"
wait "$fake_right" 2> /dev/null || true
echo "fake gige test: right camera killed"
sleep 2
start_right
echo "fake gige test: right camera started again"
status=0
wait "$cam" || status=$?
cam=""
if [[ $status -ne 0 ]]; then
  echo "fake gige test: palace_camera exited $status" >&2
  cat "$work/camera.err" >&2
  exit 1
fi
cat "$work/camera.err"

python3 - "$work/counts.json" "$work/stereo.lcmlog" << 'EOF'
import json, struct, sys

counts = json.load(open(sys.argv[1]))
problems = []
def check(ok, what):
    if not ok:
        problems.append(what)

pairs = counts["pairs_published"]
left, right = counts["cameras"]["left"], counts["cameras"]["right"]
check(pairs >= 300, f"{pairs} pairs published, not ≥ 300")
check(right["losses"] >= 1 and right["reconnects"] >= 1,
      f"right camera: {right['losses']} losses, {right['reconnects']} reconnects")
check(len(counts["reconnects"]) >= 1 and "first_frame_monotonic_us" in counts["reconnects"][0],
      "no reconnect with a first frame after it recorded")
check(left["losses"] == 0, f"left camera lost {left['losses']} times (only the right was killed)")
# Every pair published is two complete frames: at most as many as the complete frames a side.
for name, cam in (("left", left), ("right", right)):
    check(pairs <= cam["received"] - cam["incomplete"],
          f"{pairs} pairs but {name} has {cam['received'] - cam['incomplete']} complete frames")

# The log read back (LCM's log format: big-endian event headers, then the message: its 8-byte
# type fingerprint and stereo_image_pair_t's fields).
data = open(sys.argv[2], "rb").read()
pos, n, last_seq, last_utime = 0, 0, -1, 0
ids = set()
while pos < len(data):
    sync, _event, _t, chan_len, data_len = struct.unpack_from(">IqqII", data, pos)
    if sync != 0xEDA1DA01:
        problems.append(f"bad sync word at byte {pos}")
        break
    pos += 28
    channel = data[pos:pos + chan_len].decode()
    msg = data[pos + chan_len:pos + chan_len + data_len]
    pos += chan_len + data_len
    if channel != "PALACE_STEREO_IMAGES":
        continue
    m = 8
    utime, seq = struct.unpack_from(">qq", msg, m); m += 16
    for _ in range(2):
        (slen,) = struct.unpack_from(">I", msg, m); m += 4
        ids.add(msg[m:m + slen - 1].decode()); m += slen
    width, height, encoding = struct.unpack_from(">iib", msg, m); m += 9
    (lsize,) = struct.unpack_from(">i", msg, m); m += 4 + lsize
    (rsize,) = struct.unpack_from(">i", msg, m); m += 4 + rsize
    check((width, height, encoding, lsize, rsize) == (320, 240, 0, 76800, 76800),
          f"message {seq}: {width}x{height} encoding {encoding}, {lsize} + {rsize} bytes")
    check(m == len(msg), f"message {seq}: {len(msg) - m} bytes left over")
    check(seq == last_seq + 1, f"seq {seq} after {last_seq}")
    check(utime > last_utime, f"message {seq}: stamp {utime} not after {last_utime}")
    last_seq, last_utime, n = seq, utime, n + 1
check(n == pairs, f"{n} pairs in the log, {pairs} counted")
check(ids == {"PALACE-L", "PALACE-R"}, f"camera ids {sorted(ids)}")
if problems:
    print("fake gige test: " + "\n  ".join(problems[:20]), file=sys.stderr)
    sys.exit(1)
r = counts["reconnects"][0]
print(f"fake gige test: {pairs} pairs, {n} read back; left {left['received']} frames of "
      f"{left['triggers']} triggers, right {right['received']} of {right['triggers']}; "
      f"incomplete {left['incomplete']} + {right['incomplete']}, refused pairs "
      f"{counts['pairs_refused_incomplete']}, unpaired {counts['unpaired_left']} + "
      f"{counts['unpaired_right']}; skew mean {counts['skew']['mean_us']:.0f} µs max "
      f"{counts['skew']['max_us']:.0f} µs; loss detected in {r['detect_s']:.2f} s, outage "
      f"{r.get('outage_s', 0):.2f} s; CPU {1e3 * counts['cpu_s_per_frame']:.2f} ms a frame")
EOF
rm -f "$work/stereo.lcmlog"  # 46 MB; the counts and the outputs stay

# Phase 2: both cameras lose 1 % of their GVSP packets (arv-fake-gv-camera's -r, per thousand),
# so that many frames (about 40 %) come incomplete: they are counted, and every pair that
# holds one is refused, never published.
kill $fake_left $fake_right 2> /dev/null || true
wait $fake_left $fake_right 2> /dev/null || true
arv-fake-gv-camera-0.8 -i 127.0.0.1 -s PALACE-L -r 10 > "$work/fake_left_loss.log" 2>&1 &
fake_left=$!
arv-fake-gv-camera-0.8 -i 127.0.0.2 -s PALACE-R -r 10 > "$work/fake_right_loss.log" 2>&1 &
fake_right=$!
sleep 1
"$camera" --backend aravis --left 127.0.0.1 --right 127.0.0.2 \
  --lcm "file://$work/lossy.lcmlog?mode=w" --width 320 --height 240 --rate 20 --duration 5 \
  --counts "$work/lossy_counts.json" -q > /dev/null
python3 - "$work/lossy_counts.json" << 'EOF'
import json, sys
c = json.load(open(sys.argv[1]))
left, right = c["cameras"]["left"], c["cameras"]["right"]
pairs, refused = c["pairs_published"], c["pairs_refused_incomplete"]
problems = []
if not (left["incomplete"] > 0 and right["incomplete"] > 0):
    problems.append(f"incomplete frames {left['incomplete']}, {right['incomplete']}: none lost?")
if refused == 0:
    problems.append("no pair refused for an incomplete frame")
if pairs == 0:
    problems.append("no pair published at 1 % packet loss")
for name, cam in (("left", left), ("right", right)):
    if pairs > cam["received"] - cam["incomplete"]:
        problems.append(f"{pairs} pairs but {name} has {cam['received'] - cam['incomplete']} "
                        "complete frames: a pair held an incomplete one")
if problems:
    print("fake gige test (packet loss): " + "\n  ".join(problems), file=sys.stderr)
    sys.exit(1)
print(f"fake gige test (1 % packet loss): {left['received']} + {right['received']} frames, "
      f"{left['incomplete']} + {right['incomplete']} incomplete; {pairs} pairs published, "
      f"{refused} refused for an incomplete frame")
EOF
rm -f "$work/lossy.lcmlog"

# Phase 3: a hardware trigger that never comes (nothing drives Line0): no frame, so after 3 s
# palace_camera fails (exit 1) naming it, instead of ending as if it had streamed.
status=0
"$camera" --backend aravis --left 127.0.0.1 --right 127.0.0.2 \
  --lcm "file://$work/silent.lcmlog?mode=w" --trigger hardware --duration 3 -q \
  > /dev/null 2> "$work/silent.err" || status=$?
if [[ $status -ne 1 ]] || ! grep -q "no stereo pair in 3 s" "$work/silent.err"; then
  echo "fake gige test: a silent run exited $status: $(cat "$work/silent.err")" >&2
  exit 1
fi
echo "fake gige test: no trigger, no frame: exit 1 ($(cat "$work/silent.err"))"
rm -f "$work/silent.lcmlog"
