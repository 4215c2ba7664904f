#!/usr/bin/env bash
# Runs palace_bench_image_transport (stereo pairs over LCM udpm) inside a private network
# namespace that has only loopback, so that no multicast packet can leave the machine
# (docs/messages.md, "Network"). Builds nothing: build the bench first, e.g.
#   cmake --build build/release --target palace_bench_image_transport
#
#   scripts/bench-image-transport.sh [BENCH] [bench options...]
#     BENCH   the executable (default build/release/tools/bench/palace_bench_image_transport)
#   e.g. scripts/bench-image-transport.sh --json transport.json      (60 s per encoding)
#        scripts/bench-image-transport.sh --encoding png --duration-s 10
# Needs root (unshare -n) and iproute2's ip.
set -euo pipefail
cd "$(dirname "$0")/.."

bench=build/release/tools/bench/palace_bench_image_transport
if [[ $# -gt 0 && $1 != -* ]]; then
  bench=$1
  shift
fi
if [[ ! -x $bench ]]; then
  echo "bench-image-transport: $bench is not an executable (build palace_bench_image_transport)" >&2
  exit 2
fi
# "$0" inside sh -c is the bench, "$@" its options: no quoting of the arguments by hand.
exec unshare -n sh -c 'ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec "$0" "$@"' \
  "$(realpath "$bench")" "$@"
