#include "matching_kernels.hpp"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>

#include "simd_targets.hpp"
#if PALACE_X86_DISPATCH
#include <immintrin.h>
#endif

// The vector helpers are always inlined, so no vector crosses a call and the ABI note about
// 32-byte vectors without AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

#define PALACE_INLINE inline __attribute__((always_inline))

namespace palace::stereo::detail {
namespace {

#if PALACE_X86_DISPATCH
#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,avx512vl,avx512vpopcntdq,avx2,popcnt")
#define PALACE_KERNEL_ISA 2
namespace avx512 {
#include "matching_kernels.inc"
}  // namespace avx512
#undef PALACE_KERNEL_ISA
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx2,popcnt")
#define PALACE_KERNEL_ISA 1
namespace avx2 {
#include "matching_kernels.inc"
}  // namespace avx2
#undef PALACE_KERNEL_ISA
#pragma GCC pop_options
#endif

#define PALACE_KERNEL_ISA 0
namespace baseline {
#include "matching_kernels.inc"
}  // namespace baseline
#undef PALACE_KERNEL_ISA

}  // namespace

// Run-time dispatch to the widest build the CPU runs. (GCC's target_clones picks an AVX-512
// clone by CPU model, which misses AMD's AVX-512 parts, and cannot ask for the vector popcount;
// this checks the features themselves.)
namespace {

std::atomic<Isa> g_isa{Isa::kUnknown};

Isa Detect() {
#if PALACE_X86_DISPATCH
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
      __builtin_cpu_supports("avx512vpopcntdq"))
    return Isa::kAvx512;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt")) return Isa::kAvx2;
#endif
  return Isa::kBaseline;
}

}  // namespace

Isa ActiveIsa() {
  Isa isa = g_isa.load(std::memory_order_relaxed);
  if (isa == Isa::kUnknown) {
    isa = Detect();
    g_isa.store(isa, std::memory_order_relaxed);
  }
  return isa;
}

bool SetIsa(Isa isa) {
  if (isa == Isa::kUnknown || static_cast<int>(isa) > static_cast<int>(Detect())) return false;
  g_isa.store(isa, std::memory_order_relaxed);
  return true;
}

const char* IsaName(Isa isa) {
  switch (isa) {
    case Isa::kAvx512:
      return "avx512";
    case Isa::kAvx2:
      return "avx2";
    case Isa::kBaseline:
      return "baseline";
    case Isa::kUnknown:
      break;
  }
  return "unknown";
}

// Name(Params) calls the build ActiveIsa() names.
#if PALACE_X86_DISPATCH
#define PALACE_DISPATCH(Name, Params, Args) \
  void Name Params {                        \
    switch (ActiveIsa()) {                  \
      case Isa::kAvx512:                    \
        return avx512::Name Args;           \
      case Isa::kAvx2:                      \
        return avx2::Name Args;             \
      default:                              \
        return baseline::Name Args;         \
    }                                       \
  }
#else
#define PALACE_DISPATCH(Name, Params, Args) \
  void Name Params {                        \
    return baseline::Name Args;             \
  }
#endif

PALACE_DISPATCH(CensusRow, (const std::uint8_t* const rows[5], int W, std::uint32_t* out),
                (rows, W, out))
PALACE_DISPATCH(UpdateCensusColumns,
                (std::uint16_t * colsum, std::uint8_t* ring_row, const std::uint32_t* left,
                 const std::uint32_t* right_padded, int W, int D),
                (colsum, ring_row, left, right_padded, W, D))
PALACE_DISPATCH(UpdateSadColumns,
                (std::uint16_t * colsum, std::uint8_t* ring_row, const std::uint8_t* left,
                 const std::uint8_t* right_padded, int W, int D),
                (colsum, ring_row, left, right_padded, W, D))
PALACE_DISPATCH(WindowSums, (const std::uint16_t* colsum, int W, int D, int r, std::uint16_t* cost),
                (colsum, W, D, r, cost))
PALACE_DISPATCH(WinnerTakeAllRow,
                (const std::uint16_t* cost, int W, int D, int r, std::int32_t* best_k,
                 std::uint32_t* best, std::uint32_t* second),
                (cost, W, D, r, best_k, best, second))
PALACE_DISPATCH(RightBestRow, (const std::uint16_t* cost, int W, int D, int r, RightMatches right),
                (cost, W, D, r, right))
PALACE_DISPATCH(SemiGlobalRow,
                (const std::uint16_t* cost, int D, int x0, int x1, std::uint16_t p1,
                 std::uint16_t p2, bool diagonals, bool first_row, SemiGlobalRows* rows,
                 RightMatches right, std::uint16_t* path_sum, std::int32_t* best_k,
                 std::uint32_t* best, std::uint32_t* second),
                (cost, D, x0, x1, p1, p2, diagonals, first_row, rows, right, path_sum, best_k, best,
                 second))
PALACE_DISPATCH(RefineColumnSums,
                (const float* left, const float* right, std::ptrdiff_t step, int rows, int count,
                 const RefineColumns& out),
                (left, right, step, rows, count, out))

}  // namespace palace::stereo::detail
