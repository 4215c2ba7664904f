# Fails if x86-only code appears outside the files that guard it (src/stereo/simd_targets.hpp's
# PALACE_X86_DISPATCH): an unguarded intrinsic header, target attribute or CPU-feature check
# builds on x86-64 and breaks the build on aarch64 and every other CPU.
#   cmake -DSOURCE_DIR=<palace> -P x86_guard_check.cmake
cmake_minimum_required(VERSION 3.25)
file(GLOB_RECURSE sources RELATIVE ${SOURCE_DIR}
  ${SOURCE_DIR}/src/*.cpp ${SOURCE_DIR}/src/*.hpp ${SOURCE_DIR}/src/*.inc
  ${SOURCE_DIR}/include/*.hpp ${SOURCE_DIR}/sim/*.cpp ${SOURCE_DIR}/sim/*.hpp
  ${SOURCE_DIR}/tools/*.cpp ${SOURCE_DIR}/tools/*.hpp)
# The guard itself, and the kernels compiled inside it (matching_kernels.inc's intrinsics are
# under PALACE_KERNEL_ISA >= 1, which only the guarded x86 builds define).
set(allowed src/stereo/simd_targets.hpp src/stereo/matching_kernels.cpp
            src/stereo/matching_kernels.inc)
set(pattern "target_clones|#pragma GCC target|[a-z]*intrin\\.h|__builtin_cpu_|_mm(256|512)?_[a-z]|__m(128|256|512)")
set(offenders "")
foreach(f IN LISTS sources)
  if(f IN_LIST allowed)
    continue()
  endif()
  file(STRINGS ${SOURCE_DIR}/${f} hits REGEX "${pattern}")
  foreach(line IN LISTS hits)
    string(STRIP "${line}" line)
    list(APPEND offenders "${f}: ${line}")
  endforeach()
endforeach()
list(LENGTH sources n)
if(n LESS 50)
  message(FATAL_ERROR "found only ${n} sources under ${SOURCE_DIR}: wrong SOURCE_DIR?")
endif()
if(offenders)
  list(JOIN offenders "\n  " text)
  message(FATAL_ERROR "x86-only code outside src/stereo/simd_targets.hpp's guard "
                      "(use PALACE_CLONES_AVX2 / PALACE_X86_DISPATCH):\n  ${text}")
endif()
message(STATUS "x86-only code guarded: ${n} sources checked")
