#!/usr/bin/env bash
# Runs a palace_campaign campaign (mission or slad) as a Slurm job array: one shard a task
# (palace_campaign ... --shard i/N -o DIR/shard_i), then a merge job that waits for them all
# (afterok) and writes the whole campaign into DIR (palace_campaign merge). Slurm schedules,
# retries and accounts; palace only shards and merges (docs/mission.md, "Campaigns").
#
#   scripts/slurm_campaign.sh [--shards N] [--wait] [--sbatch "ARGS"] -o DIR -- SUBCOMMAND ARGS...
#   e.g. scripts/slurm_campaign.sh --shards 16 --wait -o out/missions -- mission --trials 200
#
#   --shards N        array tasks (default 8); trial t runs in task t % N + 1
#   --wait            return when the merge job has ended, with its exit status (default:
#                     print the job ids and return)
#   --sbatch "ARGS"   extra sbatch options for every job, e.g. "--partition=cpu --time=2:00:00"
#   -o DIR            the campaign's folder: shard_<i>/, logs/, and the merged outputs
# Environment: PALACE_CAMPAIGN, the palace_campaign to run (default: build/release's, else the
# one on PATH); it must be reachable at that path from the compute nodes.
set -euo pipefail

shards=8 wait=0 extra="" out=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --shards) shards=$2; shift 2 ;;
    --wait) wait=1; shift ;;
    --sbatch) extra=$2; shift 2 ;;
    -o) out=$2; shift 2 ;;
    --) shift; break ;;
    -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "slurm_campaign: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
if [[ -z "$out" || $# -eq 0 ]]; then
  echo "slurm_campaign: give -o DIR and, after --, the campaign (e.g. -- mission --trials 200)" >&2
  exit 2
fi
if ! [[ "$shards" =~ ^[1-9][0-9]*$ ]]; then
  echo "slurm_campaign: --shards must be a whole number >= 1, got '$shards'" >&2
  exit 2
fi
for a in "$@"; do
  case "$a" in
    --shard|--shard=*|-o|--output|--output=*)
      echo "slurm_campaign: '$a' is set per task; leave it out of the campaign's arguments" >&2
      exit 2 ;;
  esac
done
command -v sbatch > /dev/null || { echo "slurm_campaign: sbatch not found (Slurm's client)" >&2; exit 1; }

here=$(cd "$(dirname "$0")/.." && pwd)
campaign=${PALACE_CAMPAIGN:-}
if [[ -z "$campaign" ]]; then
  if [[ -x "$here/build/release/tools/palace_campaign" ]]; then
    campaign=$here/build/release/tools/palace_campaign
  else
    campaign=$(command -v palace_campaign || true)
  fi
fi
[[ -x "$campaign" ]] || { echo "slurm_campaign: palace_campaign not found (set PALACE_CAMPAIGN)" >&2; exit 1; }
mkdir -p "$out/logs"
out=$(cd "$out" && pwd)

# The campaign's arguments, quoted once for the job scripts.
quoted=$(printf ' %q' "$@")
# shellcheck disable=SC2086
array_id=$(sbatch --parsable $extra --job-name=palace_campaign --array="1-${shards}" \
  --output="$out/logs/shard_%a.log" \
  --wrap="exec $(printf %q "$campaign")${quoted} --shard \${SLURM_ARRAY_TASK_ID}/${shards} -o $(printf %q "$out")/shard_\${SLURM_ARRAY_TASK_ID}")
array_id=${array_id%%;*}
dirs=""
for i in $(seq 1 "$shards"); do dirs+=" $(printf %q "$out/shard_$i")"; done
# shellcheck disable=SC2086
merge_id=$(sbatch --parsable $extra --job-name=palace_merge --dependency="afterok:${array_id}" \
  --kill-on-invalid-dep=yes --output="$out/logs/merge.log" \
  --wrap="exec $(printf %q "$campaign") merge${dirs} -o $(printf %q "$out")")
merge_id=${merge_id%%;*}
echo "slurm_campaign: array job ${array_id} (${shards} tasks), merge job ${merge_id}; logs in $out/logs"
[[ $wait -eq 1 ]] || exit 0

# Wait for the merge job to leave the queue, then report how it ended.
while squeue -h -j "$merge_id" 2> /dev/null | grep -q .; do sleep 1; done
if [[ -s "$out/summary.json" && "$out/summary.json" -nt "$out/logs/shard_1.log" ]] &&
   grep -q "palace_campaign: merged" "$out/logs/merge.log" 2> /dev/null; then
  echo "slurm_campaign: merged into $out/summary.json"
  exit 0
fi
echo "slurm_campaign: the campaign did not complete; see $out/logs/" >&2
tail -n 5 "$out"/logs/*.log >&2 || true
exit 1
