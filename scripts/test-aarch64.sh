#!/usr/bin/env bash
# Builds palace for aarch64 (the usual flight computer: Jetson, Raspberry Pi) on this x86-64
# machine and runs its test suite there under qemu's user-mode emulator:
#   1. an arm64 Debian 12 root with palace's -dev packages (build/aarch64-sysroot, made once with
#      mmdebstrap from this machine's own apt sources; about 1.3 GB, a minute or two);
#   2. palace cross-compiled against it (build/aarch64, Release, unity; the x86-64 build's
#      warnings-as-errors; cmake/toolchains/aarch64-linux-gnu.cmake);
#   3. ctest under qemu-aarch64, every test but package.* (below): the test executables, the
#      tools they start and the renderer's Mesa (llvmpipe) are all arm64 code, emulated.
# Emulation makes the suite slow (about 13 minutes of tests on two cores):
# ctest arguments choose a part (e.g. -L unit, -R stereo).
# Not part of CI (scripts/test.sh); it complements scripts/check-aarch64.sh (every unit compiled
# with the cross compiler alone, the kernel digests compared) with a linked build and its tests.
#
# Tests that start palace's tools run arm64 programs from a test process, so the kernel must
# hand arm64 executables to qemu: the script registers Debian's qemu-aarch64 binfmt handler
# (root; it lasts until the next reboot) when it is not registered already.
#
#   scripts/test-aarch64.sh [ctest arguments...]
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-deps.sh --cross-aarch64
root="$(pwd)/build/aarch64-sysroot"
build=build/aarch64
jobs=$(nproc)

# The arm64 packages: those of install-deps.sh that hold libraries, headers or CMake packages
# (the tools, Python and Mesa's drivers come from this machine or are arm64 dependencies).
ROOT_PACKAGES=(
  libc6-dev libstdc++-12-dev libgcc-12-dev
  libeigen3-dev libopencv-dev libopencv-contrib-dev libceres-dev
  libyaml-cpp-dev nlohmann-json3-dev libpng-dev
  liblcm-dev libssl-dev
  libegl-dev libgles-dev libgl-dev libosmesa6-dev libegl-mesa0 libgbm-dev
  libaravis-dev libusb-1.0-0-dev libv4l-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)
stamp="${root}/.palace-packages"
if [ ! -f "${stamp}" ] || [ "$(cat "${stamp}")" != "${ROOT_PACKAGES[*]}" ]; then
  echo "=== test-aarch64: arm64 root (${root}) ==="
  sources=/etc/apt/sources.list.d/debian.sources
  [ -f "${sources}" ] || sources=/etc/apt/sources.list
  rm -rf "${root}"
  mkdir -p "$(dirname "${root}")"
  include=$(IFS=,; echo "${ROOT_PACKAGES[*]}")
  # extract: the packages and their dependencies unpacked, no maintainer scripts run.
  mmdebstrap --mode=root --variant=extract --architectures=arm64 --include="${include}" \
    bookworm "${root}" "${sources}"
  # Links that would point outside the root once it is not / (libz.so -> /lib/...) are made
  # relative, and the BLAS / LAPACK links that update-alternatives would have made are made
  # as on this machine (ATLAS's).
  /usr/bin/python3 - "${root}" <<'PY'
import os, sys
root = os.path.abspath(sys.argv[1])
for folder, dirs, files in os.walk(root):
    for name in dirs + files:
        path = os.path.join(folder, name)
        if os.path.islink(path) and os.readlink(path).startswith("/"):
            target = root + os.readlink(path)
            os.unlink(path)
            os.symlink(os.path.relpath(target, folder), path)
PY
  lib="${root}/usr/lib/aarch64-linux-gnu"
  for name in blas lapack; do
    ln -sf "atlas/lib${name}.so" "${lib}/lib${name}.so"
    ln -sf "atlas/lib${name}.so.3" "${lib}/lib${name}.so.3"
  done
  echo "${ROOT_PACKAGES[*]}" > "${stamp}"
fi

echo "=== test-aarch64: cross build (${build}) ==="
cmake -S . -B "${build}" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_UNITY_BUILD=ON \
  -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake -DCMAKE_SYSROOT="${root}"
cmake --build "${build}" -j "${jobs}"

echo "=== test-aarch64: arm64 executables to qemu ==="
binfmt=/proc/sys/fs/binfmt_misc
if [ ! -f "${binfmt}/register" ]; then
  mount -t binfmt_misc binfmt_misc "${binfmt}"
fi
if [ ! -f "${binfmt}/qemu-aarch64" ]; then
  cat /usr/lib/binfmt.d/qemu-aarch64.conf > "${binfmt}/register"
fi
# qemu finds the arm64 dynamic loader and libraries (and Mesa's drivers) in the root.
export QEMU_LD_PREFIX="${root}"
# An arm64 tool started directly, as the tests start them: through the kernel's handler.
if ! version=$("${build}/tools/palace_cmod" --version); then
  echo "test-aarch64: arm64 programs do not run (binfmt handler, ${binfmt}/qemu-aarch64)" >&2
  exit 1
fi
echo "test-aarch64: arm64 programs run under qemu: ${version}"

echo "=== test-aarch64: tests under qemu ==="
# package.*: the downstream project it builds would need this machine's compiler to target
# the root as well; the native suite covers it.
ctest --test-dir "${build}" --output-on-failure -j "${jobs}" --timeout 3600 -E '^package\.' \
  "$@"
echo "=== test-aarch64: passed ==="
