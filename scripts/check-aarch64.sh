#!/usr/bin/env bash
# Checks that palace builds and computes the same on aarch64, the usual flight computer, from
# this x86-64 machine:
#   1. every source file of the build (libraries, tools, benchmarks, tests) compiled by the
#      aarch64 cross compiler with the build's own flags (-Werror included), taken from CMake's
#      compile_commands.json;
#   2. the stereo kernels' digest (test/stereo/kernel_digest.cpp: every kernel's output on fixed
#      rows) built for aarch64, run under qemu, and compared with the host's: the portable code
#      must give the same bits on both CPUs.
# It compiles each source on its own (what a unity build can hide) against this machine's
# headers, and links nothing but the digest: scripts/test-aarch64.sh links the whole project
# against an arm64 root and runs the suite under qemu. Installs the cross compiler and qemu-user
# first.
#
#   scripts/check-aarch64.sh        (about six minutes on two cores)
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-deps.sh --cross-aarch64
CXX_CROSS=aarch64-linux-gnu-g++
work=build/aarch64-check
jobs=$(nproc)

echo "=== check-aarch64: configure (host, one source a compile unit) ==="
mkdir -p "${work}"
cmake -S . -B "${work}/host" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_UNITY_BUILD=OFF \
  > "${work}/configure.log"
# Sources the build generates (the tools' build_info.cpp) are made by the host build.
cmake --build "${work}/host" --target palace_build_info > /dev/null
mkdir -p "${work}/objects"

echo "=== check-aarch64: compile every source for aarch64 ==="
# Each command with the host compiler swapped for the cross one and the object sent to a
# scratch folder. (The cross compiler searches its own sysroot first, then /usr/include, so
# the host's library headers — OpenCV, Eigen, Ceres, EGL — are found as on the host.)
/usr/bin/python3 - "$(pwd)/${work}" "${CXX_CROSS}" > "${work}/commands.sh" <<'PY'
import json, shlex, sys
work, cxx = sys.argv[1], sys.argv[2]  # work: absolute, as each command runs in its own folder
entries = json.load(open(f"{work}/host/compile_commands.json"))
for i, e in enumerate(entries):
    args = shlex.split(e["command"])
    # -Wno-psabi: GCC's notes that aarch64 passes some aggregates unlike GCC < 10.1 did.
    args[0:1] = [cxx, "-Wno-psabi"]
    out = args.index("-o")
    args[out + 1] = f"{work}/objects/{i}.o"
    print(f"cd {shlex.quote(e['directory'])} && " + " ".join(shlex.quote(a) for a in args)
          + f" || {{ echo 'FAILED: {e['file']}'; exit 1; }}")
PY
total=$(wc -l < "${work}/commands.sh")
if ! tr '\n' '\0' < "${work}/commands.sh" | xargs -0 -P "${jobs}" -n 1 bash -c; then
  echo "check-aarch64: an aarch64 compile failed (above)" >&2
  exit 1
fi
echo "check-aarch64: ${total} compile units built for aarch64"

echo "=== check-aarch64: stereo kernel digests, host against aarch64 under qemu ==="
digest_sources=(test/stereo/kernel_digest.cpp src/stereo/matching_kernels.cpp)
g++ -std=c++20 -O2 -Wno-psabi -Isrc "${digest_sources[@]}" -o "${work}/digest-host"
"${CXX_CROSS}" -std=c++20 -O2 -Wno-psabi -static -Isrc "${digest_sources[@]}" -o "${work}/digest-aarch64"
"${work}/digest-host" > "${work}/digest-host.txt"
qemu-aarch64 "${work}/digest-aarch64" > "${work}/digest-aarch64.txt"
if ! diff "${work}/digest-host.txt" "${work}/digest-aarch64.txt"; then
  echo "check-aarch64: the aarch64 kernels differ from the host's (diff above)" >&2
  exit 1
fi
echo "check-aarch64: $(wc -l < "${work}/digest-host.txt") kernel digests identical on x86-64 and aarch64"
echo "=== check-aarch64: passed ==="
