#!/usr/bin/env bash
# Installs the Debian 12 packages palace needs to build, test and run.
# Idempotent: when every package is already present it exits without touching apt.
#   scripts/install-deps.sh [--cross-aarch64]
#   --cross-aarch64  also the aarch64 cross compiler, qemu's user-mode emulator and mmdebstrap
#                    (which makes the arm64 root), for scripts/check-aarch64.sh and
#                    scripts/test-aarch64.sh
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config clang-format
  # core numerics, vision, optimisation
  libeigen3-dev libopencv-dev libopencv-contrib-dev libceres-dev
  # file formats
  libyaml-cpp-dev nlohmann-json3-dev libpng-dev
  # messaging
  liblcm-dev liblcm-bin
  # signed operator commands (HMAC-SHA256, libcrypto)
  libssl-dev
  # rendering (simulator)
  libegl-dev libgles-dev libgl-dev libosmesa6-dev libegl-mesa0 libgbm-dev
  # drivers
  libaravis-dev aravis-tools aravis-tools-cli libusb-1.0-0-dev libv4l-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # libFuzzer targets (scripts/fuzz.sh, PALACE_FUZZ: Clang 14 and its fuzzer runtime)
  clang libclang-rt-14-dev
  # campaigns on Slurm job arrays (scripts/slurm_campaign.sh; its test starts a one-node Slurm)
  slurmctld slurmd slurm-client munge
  # oracle for the CAHVOR tests (mrcal's Python bindings, needs /usr/bin/python3)
  python3-mrcal python3-numpy
)
for arg in "$@"; do
  case "$arg" in
    --cross-aarch64) PACKAGES+=(g++-aarch64-linux-gnu qemu-user qemu-user-binfmt mmdebstrap) ;;
    *) echo "install-deps: unknown option $arg" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${missing[@]}"
echo "install-deps: done"
