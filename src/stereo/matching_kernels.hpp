// Inner loops of the disparity matcher, one image row at a time. Internal to palace::stereo.
//
// Layout: a row of costs is W pixels × D disparities, disparity innermost and stored reversed,
// k = D − 1 − d, so that for a left pixel x the right pixels x − d are the contiguous run
// Rp[x + 1 + k] of the right row padded with D values on the left. D is a multiple of 16 (the
// matcher validates it), so every loop over k is a whole number of 16-lane vectors. On x86-64
// each kernel is built for AVX-512 (BW, VL and vector popcount), AVX2 and the baseline (SSE2),
// and the widest the CPU runs is called; elsewhere only the portable build exists
// (simd_targets.hpp), and the same bits come out (scripts/check-aarch64.sh).
#pragma once

#include <cstddef>
#include <cstdint>

namespace palace::stereo::detail {

// Numbered as PALACE_KERNEL_ISA (matching_kernels.inc): wider builds have larger values.
enum class Isa { kUnknown = -1, kBaseline = 0, kAvx2 = 1, kAvx512 = 2 };
Isa ActiveIsa();
// Forces a narrower build (tests compare them); false if the CPU cannot run it or it is not
// built (only kBaseline is, off x86-64).
bool SetIsa(Isa isa);
const char* IsaName(Isa isa);

// Semi-global path rows carry one guard value on each side of the D costs (so the ±1-disparity
// neighbours are plain loads) and start on a 32-byte boundary.
inline constexpr int kPathGuard = 8;
inline int PathStride(int D) {
  return D + 2 * kPathGuard;
}
// Larger than any path cost plus p2, and small enough that adding p1 cannot wrap 16 bits.
inline constexpr std::uint16_t kPathGuardValue = 0x7fff;

// 5×5 census signatures of one row (24 bits, neighbour darker than the centre, raster order
// from the most significant bit). rows: the five rows of a 2-pixel replicated border, centred
// on the output row, each W + 4 wide.
void CensusRow(const std::uint8_t* const rows[5], int W, std::uint32_t* out);

// One new row entering the vertical window: for every pixel x and k, h = the per-pixel cost
// (census: popcount(L[x] ^ Rp[x + 1 + k]); SAD: |L[x] − Rp[x + 1 + k]|); colsum += h − ring_row;
// ring_row = h. ring_row holds the costs of the row that leaves the window (zeros at the start).
void UpdateCensusColumns(std::uint16_t* colsum, std::uint8_t* ring_row, const std::uint32_t* left,
                         const std::uint32_t* right_padded, int W, int D);
void UpdateSadColumns(std::uint16_t* colsum, std::uint8_t* ring_row, const std::uint8_t* left,
                      const std::uint8_t* right_padded, int W, int D);

// Window sums along the row: cost[x] = Σ colsum[x − r … x + r] for r ≤ x < W − r.
void WindowSums(const std::uint16_t* colsum, int W, int D, int r, std::uint16_t* cost);

// Winner-take-all per pixel x ∈ [r, W − r) over k ≥ k_min(x) = max(0, D − 1 − (x − r)): the
// lowest cost (lowest k on ties), its k, and the lowest cost at least two disparities away
// (0xffffffff when there is none), for the uniqueness test.
void WinnerTakeAllRow(const std::uint16_t* cost, int W, int D, int r, std::int32_t* best_k,
                      std::uint32_t* best, std::uint32_t* second);

// The right image's best match for every right pixel of a row, for the left–right test: the
// lowest cost over the left pixels x = xr + d that see it, and its d (lowest d on ties). Both
// arrays are indexed by xr ∈ [−D, W) (allocate W + D and point D in); cost must be 0xffff
// everywhere before a row's first fold.
struct RightMatches {
  std::uint16_t* cost = nullptr;  // null: no left–right test
  std::uint16_t* d = nullptr;
};
void RightBestRow(const std::uint16_t* cost, int W, int D, int r, RightMatches right);

// Semi-global state of one band: the previous and current rows of the three paths that come
// from the row above (straight down, from the upper left, from the upper right), each pixel's
// three path rows (PathStride apart) and their minima, plus the two horizontal paths' rows.
struct SemiGlobalRows {
  std::uint16_t* top[2];      // W × 3 × PathStride(D), guards set
  std::uint16_t* top_min[2];  // W × 3
  std::uint16_t* horizontal;  // 2 × PathStride(D), guards set (ping-pong)
  std::uint16_t* zero;        // PathStride(D) zeros: a path's restart (out = C exactly)
  int current = 0;            // which of top[] the row being computed writes
};

// Aggregates one row of window costs along the five paths, or three without the diagonals
// (Hirschmüller: out = C + min(prev[k], prev[k ± 1] + p1, min prev + p2) − min prev) over
// x ∈ [x0, x1), writes their sum to path_sum and the winner-take-all of that sum (as
// WinnerTakeAllRow) for the same x, and folds the sum into right (as RightBestRow) unless
// right.cost is null. first_row: no row above yet. Flips rows->current. best_k null: a band's
// warm-up row (the matcher starts bands early so that their paths from above converge): those
// paths alone are carried on; path_sum, best, second and right are not touched.
void SemiGlobalRow(const std::uint16_t* cost, int D, int x0, int x1, std::uint16_t p1,
                   std::uint16_t p2, bool diagonals, bool first_row, SemiGlobalRows* rows,
                   RightMatches right, std::uint16_t* path_sum, std::int32_t* best_k,
                   std::uint32_t* best, std::uint32_t* second);

// Sub-pixel refinement (subpixel_refinement.cpp): for columns i ∈ [0, count) and the `rows`
// rows from left and right (row pitch `step` floats; right already shifted by the whole-pixel
// disparity, and readable one column before its first), the sums over the rows of
// e = L[i] − R[i], Δ = R[i] − R[i − 1], eΔ, Δ² and e². The images hold whole grey levels, so every
// sum is an integer, exact in a float (below 2²⁴ for windows up to 15 × 15), in every build.
struct RefineColumns {
  float *e, *d, *ed, *dd, *ee;
};
void RefineColumnSums(const float* left, const float* right, std::ptrdiff_t step, int rows,
                      int count, const RefineColumns& out);

}  // namespace palace::stereo::detail
