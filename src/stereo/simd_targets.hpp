// Which instruction sets the stereo kernels are built for. Internal to palace::stereo.
//
// On x86-64 the hot loops are compiled more than once — AVX-512 and AVX2 beside the baseline
// (matching_kernels.cpp's builds, GCC's target_clones elsewhere) — and the widest build the CPU
// runs is picked at run time. Everywhere else (aarch64, the usual flight computer, and any other
// target GCC builds for) only the portable code is built: the same GCC vector extensions, which
// the compiler lowers to the target's own vectors (NEON on aarch64). PALACE_PORTABLE_SIMD (CMake
// option of the same name) builds the portable code alone on x86-64 too, so that the path every
// other CPU takes is built and tested here (scripts/test.sh's third build). Clang, which has
// neither `#pragma GCC target` nor GCC's lowering of vectors inside it, builds the portable code.
#pragma once

#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(PALACE_PORTABLE_SIMD)
#define PALACE_X86_DISPATCH 1
// A function built for AVX2 and the baseline, chosen by the CPU at the first call.
#define PALACE_CLONES_AVX2 __attribute__((target_clones("avx2", "default")))
#else
#define PALACE_X86_DISPATCH 0
#define PALACE_CLONES_AVX2
#endif
