#!/usr/bin/python3
"""A simulated Riegl laser on a pseudo-terminal pair against palace_rangefinder: every class of
malformed input the parser knows, a stalled line and a device reset, with counts; then the
published ranges read back from the tool's LCM log and checked against what was sent.
docs/drivers.md ("The rangefinder on a pty, measured") has its output.

  scripts/rangefinder_pty_check.py [--tools DIR] [--json FILE] [--seed N]

Exit status 0 when every good range sent was published exactly once, valid, in order (but the
good line right after each frame cut short, which the lost terminator joins to it: refused with
it), and nothing else was published as a valid range; 1 otherwise. Needs nothing but the built tools
(palace_rangefinder, palace_log) and Python 3: no serial hardware, no network (file:// LCM).
"""
import argparse, json, os, random, signal, subprocess, sys, tempfile, time


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tools", default=os.path.join(os.path.dirname(__file__), "..",
                                                    "build/release/tools"))
    ap.add_argument("--json", help="write the result here too")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    work = tempfile.mkdtemp(prefix="palace_rf_")
    link = os.path.join(work, "laser")  # a /dev/serial/by-id style name, repointed on reset
    log = os.path.join(work, "laser.lcmlog")
    counts_file = os.path.join(work, "counts.json")

    def new_pty():
        master, slave = os.openpty()
        name = os.ttyname(slave)
        tmp = link + ".new"
        os.symlink(name, tmp)
        os.replace(tmp, link)
        return master, slave

    master, slave = new_pty()
    tool = subprocess.Popen([os.path.join(a.tools, "palace_rangefinder"), "--device", link,
                             "--lcm", "file://" + log + "?mode=w", "--counts", counts_file,
                             "-q"], stdout=subprocess.DEVNULL)
    time.sleep(0.5)
    sent = {"good": 0, "garbage_bursts": 0, "cut_frames": 0, "stalled_frames": 0,
            "overlong": 0, "out_of_range": 0, "no_target": 0, "messages": 0, "malformed": 0,
            "resets": 0}
    good = []  # the ranges (mm) that must come out, in order
    joined = []  # good lines sent right after a cut frame: joined to it, so refused with it
    cut_pending = [False]

    def send(data):
        os.write(master, data)
        time.sleep(0.002)

    def good_line():
        mm = rng.randrange(500, 150000)
        (joined if cut_pending[0] else good).append(mm)
        cut_pending[0] = False
        sent["good"] += 1
        send(b"r%d.%03d;a%d\r\n" % (mm // 1000, mm % 1000, rng.randrange(256)))

    malformed = [b"r12.3.4;a10\r\n", b"r;a12\r\n", b"a100\r\n", b"r12.000;a999\r\n",
                 b"r12.000;r13.000\r\n", b"r1x2.000\r\n", b";;\r\n", b"r-\r\n"]
    for i in range(2000):
        good_line()
        k = i % 20
        if k == 3:  # random bytes, then a terminator so that the next line starts clean
            send(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 40))) + b"\r\n")
            sent["garbage_bursts"] += 1
        elif k == 5:  # a frame cut short by a new one (a lost terminator): joined, refused
            send(b"r45.6")
            sent["cut_frames"] += 1
            cut_pending[0] = True
        elif k == 7:
            send(b"x" * 100 + b"\r\n")  # longer than any result line
            sent["overlong"] += 1
        elif k == 9:
            send(rng.choice([b"r200.000;a50\r\n", b"r0.100;a50\r\n"]))
            sent["out_of_range"] += 1
        elif k == 11:
            send(b"rNO_TARGET\r\n")
            sent["no_target"] += 1
        elif k == 13:
            send(b"mERROR:LOW_BATT\r\n")
            sent["messages"] += 1
        elif k == 15:
            send(rng.choice(malformed))
            sent["malformed"] += 1
        elif k == 17 and i % 100 == 17:  # a line that stalls past --stall, its tail later
            send(b"r33.3")
            time.sleep(0.8)
            send(b"33;a10\r\n")
            sent["stalled_frames"] += 1
        if i == 1000:  # the device resets: the line hangs up, a new one appears
            os.close(master)
            os.close(slave)
            time.sleep(0.3)
            master, slave = new_pty()
            time.sleep(1.5)  # the tool tries every half second
            sent["resets"] += 1
    time.sleep(1.0)
    tool.send_signal(signal.SIGINT)
    tool.wait(timeout=10)
    counts = json.load(open(counts_file))
    csv = subprocess.run([os.path.join(a.tools, "palace_log"), "csv", log, "--channel",
                          "PALACE_LASER_RANGE"], capture_output=True, text=True, check=True)
    rows = [r.split(",") for r in csv.stdout.strip().split("\n")]
    col = {name: i for i, name in enumerate(rows[0])}
    published = [(int(r[col["valid"]]), float(r[col["range_m"]])) for r in rows[1:]]
    valid_mm = [round(rm * 1000) for v, rm in published if v]
    stamps = [int(r[col["utime"]]) for r in rows[1:]]
    result = {
        "sent": sent,
        "counts": counts,
        "published": len(published),
        "published_valid": len(valid_mm),
        "published_invalid": len(published) - len(valid_mm),
        "good_lines_joined_to_a_cut_frame": len(joined),
        "good_ranges_published_in_order": valid_mm == good,
        "bad_ranges_published": sum(1 for mm in valid_mm if mm not in set(good)),
        "stamps_monotonic": all(b >= a for a, b in zip(stamps, stamps[1:])),
    }
    print(json.dumps(result, indent=2))
    if a.json:
        json.dump(result, open(a.json, "w"), indent=2)
    ok = (result["good_ranges_published_in_order"] and result["bad_ranges_published"] == 0
          and result["stamps_monotonic"] and counts["reconnects"] >= 1)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
