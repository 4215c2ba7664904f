# Cross-compiling palace for aarch64 Linux (Jetson, Raspberry Pi and the like) with Debian's
# cross compiler (g++-aarch64-linux-gnu) against an arm64 root that holds the libraries:
#
#   cmake -S . -B build/aarch64 -G Ninja \
#     -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake -DCMAKE_SYSROOT=/path/to/root
#
# The root is any arm64 Debian 12 file tree with palace's -dev packages in it: a copy of the
# flight computer's own, or the one scripts/test-aarch64.sh makes. Where qemu-aarch64 is
# installed, ctest runs the tests through it (CMAKE_CROSSCOMPILING_EMULATOR), with the root's
# dynamic loader and libraries.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

if(NOT CMAKE_SYSROOT)
  message(FATAL_ERROR "aarch64-linux-gnu.cmake: set CMAKE_SYSROOT to an arm64 root "
                      "(-DCMAKE_SYSROOT=...; scripts/test-aarch64.sh makes one)")
endif()

# Libraries, headers and CMake packages from the root only; programs (git, python3) from
# this machine.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config reads the root's .pc files. Nothing palace finds today goes through it (every
# dependency has a CMake package); LCM and Aravis, which the messaging and drivers will need,
# have only .pc files.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${CMAKE_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR}
    "${CMAKE_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${CMAKE_SYSROOT}/usr/share/pkgconfig")

find_program(PALACE_QEMU_AARCH64 qemu-aarch64)
if(PALACE_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${PALACE_QEMU_AARCH64};-L;${CMAKE_SYSROOT}")
endif()
