#!/usr/bin/env bash
# ctest campaign.slurm_mission_array (label slurm): a real one-node Slurm (Debian's slurmctld,
# slurmd and munge, all under one temporary folder, inside a network namespace with nothing but
# loopback: the daemons listen on every address whatever their configuration says) runs a small
# mission campaign as a job array through scripts/slurm_campaign.sh, merges it, and the result
# must equal the same campaign run unsharded in one process: the same trials, outcome for
# outcome and number for number (wall times and build ids aside), and the same summary.
#
#   slurm_campaign_test.sh PALACE_CAMPAIGN SCRIPTS_DIR WORK_DIR
# Re-executes itself inside `unshare -n` first. Fails (never skips) when Slurm is missing:
# scripts/install-deps.sh installs it.
set -euo pipefail
campaign=$1 scripts=$2 work=$3

if [[ -z "${PALACE_SLURM_TEST_NS:-}" ]]; then
  export PALACE_SLURM_TEST_NS=1
  exec unshare -n bash -c 'ip link set lo up && ip addr add 127.0.0.2/8 dev lo && exec "$0" "$@"' \
    "$0" "$@"
fi
if ip -o link show | grep -v ': lo:' | grep -q 'state UP'; then
  echo "slurm test: an interface besides loopback is up; refusing to start daemons" >&2
  exit 1
fi
for tool in slurmctld slurmd munged mungekey sbatch squeue sinfo; do
  command -v "$tool" > /dev/null || PATH=$PATH:/usr/sbin
  command -v "$tool" > /dev/null ||
    { echo "slurm test: $tool not found: run scripts/install-deps.sh" >&2; exit 1; }
done

rm -rf "$work"
T=$work/slurm
mkdir -p "$T"/{etc,munge,state,spool,log,run}
chmod 755 "$work" "$T" "$T/munge"  # munged refuses parents it cannot trust
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  [[ -f $T/munge/munged.pid ]] && kill "$(cat "$T/munge/munged.pid")" 2> /dev/null || true
  wait 2> /dev/null || true
}
trap cleanup EXIT

mungekey --create --keyfile="$T/munge/munge.key" > /dev/null
chmod 600 "$T/munge/munge.key"
munged --socket="$T/munge/munge.sock" --key-file="$T/munge/munge.key" \
  --pid-file="$T/munge/munged.pid" --log-file="$T/munge/munged.log" \
  --seed-file="$T/munge/munged.seed" --force
user=$(id -un)
mem=$(awk '/MemAvailable/ {print int($2 / 2048)}' /proc/meminfo)
cpus=$(nproc)
cat > "$T/etc/slurm.conf" << EOF
ClusterName=palace
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$T/munge/munge.sock
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SchedulerParameters=batch_sched_delay=0
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/run/slurmctld.pid
SlurmdPidFile=$T/run/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ReturnToService=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=main Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$T/etc/slurm.conf
slurmctld -D -f "$SLURM_CONF" > "$T/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N localhost > "$T/log/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 1 100); do
  sinfo -h -o %T 2> /dev/null | grep -q idle && break
  sleep 0.2
done
sinfo -h -o %T | grep -q idle ||
  { echo "slurm test: the node never became idle" >&2; tail "$T"/log/*; exit 1; }

# A small campaign: 4 missions, one of them over a lot with no safe site (a short search radius
# keeps its search to a few pictures), as 2 array tasks.
args=(mission --trials 4 --seed 7 --image-size 320x240 --no-site-fraction 0.25 --search-radius 12 --timeout 900)
PALACE_CAMPAIGN=$campaign "$scripts/slurm_campaign.sh" --shards 2 --wait -o "$work/array" -- "${args[@]}"
"$campaign" "${args[@]}" -o "$work/whole" 2> "$work/whole.log"

# The same trials and summary, but for wall times, build ids and the shard/sources bookkeeping.
python3 - "$work/array" "$work/whole" << 'EOF'
import json, sys
def trials(d):
    out = []
    for line in open(d + "/trials.jsonl"):
        r = json.loads(line)
        r.pop("wall_s"); r.pop("palace_build")
        out.append(r)
    return out
def summary(d):
    s = json.load(open(d + "/summary.json"))
    s.pop("wall_s")
    for k in ("shard", "sources", "palace_builds"):
        s["campaign"].pop(k, None)
    return s
a, w = sys.argv[1], sys.argv[2]
ta, tw = trials(a), trials(w)
assert len(tw) == 4, f"unsharded run has {len(tw)} trials"
assert ta == tw, f"trials differ:\n{ta}\n{tw}"
sa, sw = summary(a), summary(w)
assert sa == sw, f"summaries differ:\n{sa}\n{sw}"
outcomes = [r["outcome"] for r in tw]
print("slurm test: array == unsharded;", len(ta), "trials:", outcomes)
EOF
for i in 1 2; do
  [[ -s $work/array/shard_$i/trials.jsonl ]] || { echo "slurm test: shard $i wrote no trials" >&2; exit 1; }
done
echo "slurm test: passed"
