// palace_stereo_kernel_digest: a digest of every stereo kernel's output (matching_kernels.hpp) on
// fixed pseudo-random rows, for each instruction-set build this CPU runs. Exits 1 if the builds
// disagree. scripts/check-aarch64.sh compares the digests of an aarch64 build, run under qemu,
// with the host's: the portable code must give the same bits on every CPU. Needs no OpenCV, so
// it cross-compiles with the kernels alone.
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "stereo/matching_kernels.hpp"

namespace {

using namespace palace::stereo::detail;

struct Lcg {  // Numerical Recipes' constants: the same sequence everywhere
  std::uint32_t state = 12345;
  std::uint32_t Next() {
    state = state * 1664525u + 1013904223u;
    return state >> 8;
  }
};

// FNV-1a over the bytes of v, continuing from h.
template <class T>
std::uint64_t Fold(const std::vector<T>& v, std::uint64_t h) {
  const auto* p = reinterpret_cast<const unsigned char*>(v.data());
  for (std::size_t i = 0; i < v.size() * sizeof(T); ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

using Digest = std::vector<std::pair<std::string, std::uint64_t>>;

Digest Run() {
  constexpr std::uint64_t kStart = 1469598103934665603ull;
  constexpr int W = 200, D = 48, r = 2, H = 24;
  Lcg rng;
  std::vector<std::vector<std::uint8_t>> image(H + 4, std::vector<std::uint8_t>(W + 4));
  for (auto& row : image)
    for (auto& p : row)
      p = static_cast<std::uint8_t>(rng.Next() & 0xff);
  const auto row_values = static_cast<std::size_t>(W) * D;
  std::vector<std::uint32_t> census(W), census_right(W + D + 1, 0);
  std::vector<std::uint16_t> colsum(row_values, 0), sad_colsum(row_values, 0), cost(row_values),
      path_sum(row_values);
  std::vector<std::uint8_t> ring(row_values, 0), sad_ring(row_values, 0), sad_left(W),
      sad_right(W + D + 1, 0);
  const auto S = static_cast<std::size_t>(PathStride(D));
  std::vector<std::uint16_t> top[2], top_min[2], horizontal(2 * S, kPathGuardValue), zero(S, 0);
  SemiGlobalRows rows{};
  for (int i = 0; i < 2; ++i) {
    top[i].assign(static_cast<std::size_t>(W) * 3 * S, kPathGuardValue);
    top_min[i].assign(static_cast<std::size_t>(W) * 3, 0);
    rows.top[i] = top[i].data();
    rows.top_min[i] = top_min[i].data();
  }
  rows.horizontal = horizontal.data();
  rows.zero = zero.data();
  std::vector<std::uint16_t> right_cost(W + D), right_d(W + D);
  const RightMatches right{right_cost.data() + D, right_d.data() + D};
  std::vector<std::int32_t> best_k(W);
  std::vector<std::uint32_t> best(W), second(W);
  std::uint64_t h_census = kStart, h_columns = kStart, h_sad = kStart, h_window = kStart,
                h_wta = kStart, h_right = kStart, h_sgm = kStart;
  for (int y = 0; y < H; ++y) {
    const std::uint8_t* five[5];
    for (int d = 0; d < 5; ++d)
      five[d] = image[static_cast<std::size_t>(y + d % 4)].data();
    CensusRow(five, W, census.data());
    h_census = Fold(census, h_census);
    for (int x = 0; x < W; ++x)
      census_right[static_cast<std::size_t>(D + x)] =
          census[static_cast<std::size_t>((x + 7) % W)] ^ (rng.Next() & 0x101);
    UpdateCensusColumns(colsum.data(), ring.data(), census.data(), census_right.data(), W, D);
    h_columns = Fold(colsum, h_columns);
    for (int x = 0; x < W; ++x) {
      sad_left[static_cast<std::size_t>(x)] =
          image[static_cast<std::size_t>(y)][static_cast<std::size_t>(x)];
      sad_right[static_cast<std::size_t>(D + x)] =
          image[static_cast<std::size_t>(y)][static_cast<std::size_t>((x + 5) % W)];
    }
    UpdateSadColumns(sad_colsum.data(), sad_ring.data(), sad_left.data(), sad_right.data(), W, D);
    h_sad = Fold(sad_colsum, h_sad);
    WindowSums(colsum.data(), W, D, r, cost.data());
    h_window = Fold(cost, h_window);
    WinnerTakeAllRow(cost.data(), W, D, r, best_k.data(), best.data(), second.data());
    h_wta = Fold(second, Fold(best, Fold(best_k, h_wta)));
    std::fill(right_cost.begin(), right_cost.end(), std::uint16_t{0xffff});
    RightBestRow(cost.data(), W, D, r, right);
    h_right = Fold(right_d, Fold(right_cost, h_right));
    std::fill(right_cost.begin(), right_cost.end(), std::uint16_t{0xffff});
    // Now and then a band's warm-up row first (the paths from above alone), which the next row's
    // sums read.
    if (y % 3 == 1)
      SemiGlobalRow(cost.data(), D, r, W - r, 50, 400, y % 2 == 0, false, &rows, {},
                    path_sum.data(), nullptr, nullptr, nullptr);
    // Five paths on even rows, three on odd ones: both kernels, and paths restarting between.
    SemiGlobalRow(cost.data(), D, r, W - r, 50, 400, y % 2 == 0, y == 0, &rows, right,
                  path_sum.data(), best_k.data(), best.data(), second.data());
    h_sgm = Fold(right_d,
                 Fold(right_cost, Fold(second, Fold(best, Fold(best_k, Fold(path_sum, h_sgm))))));
  }
  // Refinement column sums of whole grey levels in floats.
  constexpr int kStep = 64, kRows = 9, kCount = 37;
  std::vector<float> left(kStep * kRows + 8), right_f(kStep * kRows + 8);
  for (float& v : left)
    v = static_cast<float>(rng.Next() & 0xff);
  for (float& v : right_f)
    v = static_cast<float>(rng.Next() & 0xff);
  std::vector<float> e(kCount), d(kCount), ed(kCount), dd(kCount), ee(kCount);
  RefineColumnSums(left.data(), right_f.data() + 1, kStep, kRows, kCount,
                   {e.data(), d.data(), ed.data(), dd.data(), ee.data()});
  const std::uint64_t h_refine = Fold(ee, Fold(dd, Fold(ed, Fold(d, Fold(e, kStart)))));
  return {{"census", h_census},      {"census_columns", h_columns}, {"sad_columns", h_sad},
          {"window_sums", h_window}, {"winner_take_all", h_wta},    {"right_best", h_right},
          {"semi_global", h_sgm},    {"refine_columns", h_refine}};
}

}  // namespace

int main() {
  const Isa widest = ActiveIsa();
  Digest reference;
  int builds = 0;
  bool agree = true;
  for (Isa isa : {Isa::kAvx512, Isa::kAvx2, Isa::kBaseline}) {
    if (!SetIsa(isa)) continue;
    const Digest digest = Run();
    ++builds;
    if (reference.empty()) {
      reference = digest;
      for (const auto& [kernel, h] : digest)
        std::printf("%s %016llx\n", kernel.c_str(), static_cast<unsigned long long>(h));
      continue;
    }
    if (digest != reference) {
      agree = false;
      std::fprintf(stderr, "palace_stereo_kernel_digest: the %s build differs from the %s one\n",
                   IsaName(isa), IsaName(widest));
    }
  }
  SetIsa(widest);
  std::fprintf(stderr, "%d build(s) compared (%s the widest)%s\n", builds, IsaName(widest),
               agree ? ", all agree" : "");
  return agree ? 0 : 1;
}
