#include "palace/stereo/subpixel_refinement.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <tuple>
#include <vector>

#include "matching_kernels.hpp"
#include "simd_targets.hpp"

namespace palace::stereo {
namespace {

// Sums over a window at whole-pixel shift k, of
//   e = L(x) − R(x − k)   and   Δ = R(x − k) − R(x − k − 1),
// the residual at k and its change per pixel of disparity. They are integers, kept in floats
// (vectorised without SSE4.1's 32-bit multiply) that hold them exactly: |eΔ| ≤ 255², so a 15×15
// window's sums, and every partial sum of its columns, stay below 2²⁴ and come out the same in
// any order.
struct Sums {
  float e = 0, d = 0, ed = 0, dd = 0, ee = 0;
};

// Column sums (rows y − r .. y + r) of the left columns [c0, c1) against the right columns
// shifted by k, into the buffers from index 0 (the vector kernel of matching_kernels.hpp).
// Whole vectors of eight columns: the images are padded (kPadColumns) and the buffers long
// enough, so a run's last columns need no scalar loop.
void ColumnSums(const cv::Mat& left, const cv::Mat& right, int y, int r, int c0, int c1, int k,
                const detail::RefineColumns& out) {
  detail::RefineColumnSums(left.ptr<float>(y - r) + c0, right.ptr<float>(y - r) + c0 - k,
                           static_cast<std::ptrdiff_t>(left.step[0] / sizeof(float)), 2 * r + 1,
                           (c1 - c0 + 7) & ~7, out);
}

detail::RefineColumns Columns(RefineColumnBuffer* b) {
  return {b->e.data(), b->d.data(), b->ed.data(), b->dd.data(), b->ee.data()};
}

// ⌊d⌋ for the matcher's disparities (d > −1; truncation is cheaper than floor without SSE4.1).
int WholePixel(float d) {
  return static_cast<int>(d + 1.0f) - 1;
}

// The window of the first `count` column sums.
Sums WindowAt(const detail::RefineColumns& c, int count) {
  Sums s;
  for (int i = 0; i < count; ++i) {
    s.e += c.e[i];
    s.d += c.d[i];
    s.ed += c.ed[i];
    s.dd += c.dd[i];
    s.ee += c.ee[i];
  }
  return s;
}

// The fraction t in disparity k + t at which the zero-mean squared residual of the window is
// least, with R linearly interpolated: e(t) = e + t·Δ, so d/dt Σ(e(t) − ē(t))² = 0 gives
// t = −cov(e, Δ) / var(Δ), and its squared standard error from the residual left at t,
// σ_t² = Σ(e(t) − ē(t))² / (N − 2) / Σ(Δ − Δ̄)²: large where the window cannot tell (noise, a
// surface that does not fit). Returned as N·Σ(e(t) − ē(t))² and N·Σ(Δ − Δ̄)², so the caller's
// test needs no division. False where the row has no texture in the window at all.
bool Fraction(const Sums& s, float n, float* t, float* residual, float* var_out) {
  // Floats: the products of sums reach 2⁴⁰ and lose their last bits, but cov and var keep a
  // relative precision of 10⁻⁴ or better wherever var(Δ) ≥ 1 grey level², far below the
  // refinement's own error (checked against doubles on the rendered scenes: identical means).
  const float cov = n * s.ed - s.e * s.d, var = n * s.dd - s.d * s.d;
  if (!(var >= n * n)) return false;  // var(Δ) < 1 grey level²
  *var_out = var;
  *t = -cov / var;
  *residual = n * s.ee - s.e * s.e + *t * cov;  // n·Σ(e(t) − ē(t))²
  return true;
}

// Fraction for each of a run's `count` pixels, eight at a time: pixel j's window is the column
// sums j .. j + window − 1 (sums of integers below 2²⁴, so exact in any order), and the arithmetic
// is Fraction's, lane by lane, so the floats are the same. The caller tests var ≥ n² (Fraction's
// false). Reads up to seven columns and writes up to seven results past the run.
using Lanes8f = float __attribute__((vector_size(32)));
PALACE_CLONES_AVX2 void RunFractions(const detail::RefineColumns& c, int count, int window, float n,
                                     float* t, float* residual, float* var) {
  // Through memcpy and references: no vector is passed by value (its ABI differs by build).
  const auto add = [](Lanes8f& sum, const float* p) {
    Lanes8f v;
    std::memcpy(&v, p, sizeof v);
    sum += v;
  };
  const auto store = [](float* p, const Lanes8f& v) { std::memcpy(p, &v, sizeof v); };
  for (int j = 0; j < count; j += 8) {
    Lanes8f e = {}, d = {}, ed = {}, dd = {}, ee = {};
    for (int i = 0; i < window; ++i) {
      add(e, c.e + j + i);
      add(d, c.d + j + i);
      add(ed, c.ed + j + i);
      add(dd, c.dd + j + i);
      add(ee, c.ee + j + i);
    }
    const Lanes8f cov = n * ed - e * d, v = n * dd - d * d;
    // Lanes whose var fails the caller's test divide by a small or zero var: their results are
    // never read (no trap: exceptions are masked).
    const Lanes8f tj = -cov / v;
    store(t + j, tj);
    store(residual + j, n * ee - e * e + tj * cov);
    store(var + j, v);
  }
}

// The caller's decision (RefineDisparity) for the first count − count % 8 pixels of a run at
// shift k, from RunFractions' results, lane by lane with the same comparisons: a window solved
// inside [0, 1] whose residual is small enough replaces out[j]; one whose least residual lies in
// a neighbouring interval is flagged in `neighbour` for the caller's second solve. Adds the
// windows solved and the values replaced.
using Lanes8i = int __attribute__((vector_size(32)));
PALACE_CLONES_AVX2 void RunDecide(const float* t, const float* residual, const float* var,
                                  int count, float n, int k, float max_sigma2, float max_far2,
                                  float* out, std::int32_t* neighbour, long* windows,
                                  long* refined) {
  Lanes8i solved_count = {}, refined_count = {};
  const auto k_f = static_cast<float>(k);
  for (int j = 0; j + 8 <= count; j += 8) {
    Lanes8f tj, rj, vj, oj;
    std::memcpy(&tj, t + j, sizeof tj);
    std::memcpy(&rj, residual + j, sizeof rj);
    std::memcpy(&vj, var + j, sizeof vj);
    std::memcpy(&oj, out + j, sizeof oj);
    const Lanes8i ok = vj >= n * n, inside = (tj >= 0.0f) & (tj <= 1.0f);
    const Lanes8i solved = ok & inside, away = ok & ~inside;
    const Lanes8f value = k_f + tj, change = value - oj;
    const Lanes8f distance = change < 0.0f ? -change : change;
    const Lanes8i accept =
        solved & (rj <= max_sigma2 * vj) & ((distance <= 0.5f) | (rj <= max_far2 * vj));
    const Lanes8f result = accept ? value : oj;
    std::memcpy(out + j, &result, sizeof result);
    std::memcpy(neighbour + j, &away, sizeof away);
    solved_count -= solved;  // true lanes are −1
    refined_count -= accept;
  }
  for (int i = 0; i < 8; ++i) {
    *windows += solved_count[i];
    *refined += refined_count[i];
  }
}

constexpr int kSampleRows = 8;
constexpr int kPadColumns = 16;
constexpr int kNoShift = -2;  // below any shift inside() allows (k ≥ −1)

// Histograms of positive floats in bins of 1/64 octave: a float's exponent and top six mantissa
// bits, 2⁻²⁰ to 2²⁰ (values beyond go to the end bins). A sample costs a shift, where sorting
// the samples for their median cost a millisecond a frame.
constexpr int kBinShift = 23 - 6;
constexpr std::uint32_t kFirstBin = (127u - 20u) << 6, kBins = 40u << 6;
void Count(float value, std::uint32_t* histogram) {
  const auto bin = (std::bit_cast<std::uint32_t>(std::max(value, 0.0f)) >> kBinShift);
  histogram[std::clamp(bin, kFirstBin, kFirstBin + kBins - 1) - kFirstBin] += 1;
}

// The median of the counted values: the centre of the bin holding it (within 0.3 %).
double Median(const std::vector<std::uint32_t>& histogram, std::uint64_t count) {
  std::uint64_t seen = 0;
  std::uint32_t bin = 0;
  while (bin + 1 < kBins && (seen += histogram[bin]) * 2 <= count)
    ++bin;
  return std::bit_cast<float>(((bin + kFirstBin) << kBinShift) | (1u << (kBinShift - 1)));
}

// RefineStats from the bands' windows (subpixel_refinement.hpp); the bands' histograms are summed
// into the first.
RefineStats Summarise(RefineBuffers* b, int bands, float n) {
  RefineStats s;
  RefineColumnBuffer& all = b->bands[0];
  s.windows = all.windows;
  s.refined = all.refined;
  for (int i = 1; i < bands; ++i) {
    const RefineColumnBuffer& band = b->bands[static_cast<std::size_t>(i)];
    s.windows += band.windows;
    s.refined += band.refined;
    for (std::uint32_t k = 0; k < kBins; ++k) {
      all.noise[k] += band.noise[k];
      all.gradient[k] += band.gradient[k];
    }
  }
  std::uint64_t count = 0;
  for (const std::uint32_t c : all.noise)
    count += c;
  if (count == 0) return s;
  const double noise2 = Median(all.noise, count) / 2.0;                 // σ_n²
  const double gradient2 = Median(all.gradient, count) - 2.0 * noise2;  // g²
  s.image_noise_dn = std::sqrt(noise2);
  s.texture_gradient_dn = std::sqrt(std::max(0.0, gradient2));
  // No texture above the noise: as uncertain as the refinement reports at all.
  const double bound2 = gradient2 > 0 ? 2.0 * noise2 / (static_cast<double>(n) * gradient2) *
                                            (1.0 + noise2 / gradient2)
                                      : 1.0;
  s.disparity_sigma_px = std::min(1.0, kDisparitySigmaFactor * std::sqrt(bound2));
  return s;
}

}  // namespace

Status ValidateRefineOptions(const RefineOptions& o) {
  if (o.threads < 1 || o.threads > 64)
    return MakeError(
        ErrorCode::kInvalidArgument,
        "sub-pixel refinement: threads must be 1..64, got " + std::to_string(o.threads));
  if (o.window_px == 0) return Status::Ok();
  if (o.window_px < 3 || o.window_px > 15 || o.window_px % 2 == 0)
    return MakeError(ErrorCode::kInvalidArgument,
                     "sub-pixel refinement: window must be 0 (off) or odd, 3..15 px, got " +
                         std::to_string(o.window_px));
  if (!(o.max_sigma_px > 0 && o.max_sigma_px <= 1))
    return MakeError(ErrorCode::kInvalidArgument,
                     "sub-pixel refinement: the largest standard error must be in (0, 1] px, got " +
                         std::to_string(o.max_sigma_px));
  if (!(o.max_sigma_far_px > 0 && o.max_sigma_far_px <= 1))
    return MakeError(
        ErrorCode::kInvalidArgument,
        "sub-pixel refinement: the largest standard error of a move beyond half a pixel must be "
        "in (0, 1] px, got " +
            std::to_string(o.max_sigma_far_px));
  return Status::Ok();
}

namespace {

// Float copies with kPadColumns zero columns on the right, for ColumnSums' whole vectors (the
// last column a vector reads is W + 7, in the right image W + 8).
void PadImages(const cv::Mat& left, const cv::Mat& right, RefineBuffers* b) {
  const int W = left.cols, H = left.rows;
  for (auto [image, padded, view] : {std::tuple{&left, &b->left_padded, &b->left},
                                     std::tuple{&right, &b->right_padded, &b->right}}) {
    if (padded->rows != H || padded->cols != W + kPadColumns) {
      padded->create(H, W + kPadColumns, CV_32FC1);
      for (int y = 0; y < H; ++y)
        std::fill_n(padded->ptr<float>(y) + W, kPadColumns, 0.0f);
      *view = padded->colRange(0, W);
    }
    image->convertTo(*view, CV_32F);  // into the view: its size and type, no allocation
  }
}

// Each band's column buffers at their size (no allocation after the first call).
void PrepareBands(int W, int r, int bands, bool with_stats, RefineBuffers* b) {
  if (b->bands.size() < static_cast<std::size_t>(bands))
    b->bands.resize(static_cast<std::size_t>(bands));
  // ColumnSums writes, and RunFractions reads and writes, up to 15 columns past a run.
  const auto buffer_size = static_cast<std::size_t>(W + 2 * r + 16);
  for (RefineColumnBuffer& band : b->bands) {
    for (auto* v :
         {&band.e, &band.d, &band.ed, &band.dd, &band.ee, &band.t, &band.residual, &band.var})
      if (v->size() < buffer_size) v->resize(buffer_size);
    for (auto* v : {&band.keys, &band.neighbour})
      if (v->size() < buffer_size) v->resize(buffer_size);
    if (with_stats)
      for (auto* v : {&band.noise, &band.gradient})
        v->assign(kBins, 0);
    band.windows = band.refined = 0;
  }
}

// The refinement of rows of the disparity map: rows are independent (a row reads and writes
// only its own disparities), so bands of rows run in parallel, each with its own column sums.
struct RowRefiner {
  const RefineBuffers& b;
  cv::Mat* disparity;
  int W, r;
  float n;                     // pixels in a window
  float max_sigma2, max_far2;  // the limits as residual / var ratios
  bool with_stats;

  // A disparity WholePixel can take (holes, infinities and values off the image are left alone).
  bool Usable(float d) const { return (d > -1.0f) & (d < static_cast<float>(W)); }
  // Can the window centred on x be matched at shift k (every column it reads inside)?
  bool Inside(int x, int k) const { return (x - r - k - 1 >= 0) & (x + r - k < W) & (k >= -1); }
  // One window on its own, for the second solve in a neighbouring interval (≈ 9 % of pixels),
  // through the same kernel into scratch on the stack (windows are at most 15 columns).
  Sums Window(int x, int y, int k) const {
    std::array<float, 5 * 16> scratch;
    const detail::RefineColumns columns{scratch.data(), scratch.data() + 16, scratch.data() + 32,
                                        scratch.data() + 48, scratch.data() + 64};
    ColumnSums(b.left, b.right, y, r, x - r, x + r + 1, k, columns);
    return WindowAt(columns, 2 * r + 1);
  }
  void Rows(int y_begin, int y_end, RefineColumnBuffer* columns) const;
};

void RowRefiner::Rows(int y_begin, int y_end, RefineColumnBuffer* columns) const {
  // The statistics' samples: Fraction's sums are N times what they stand for.
  const float per_residual = 1.0f / (n * (n - 2.0f)), per_var = 1.0f / (n * n);
  long windows = 0, refined_count = 0;  // in registers, not through columns
  std::int32_t* keys = columns->keys.data();
  for (int y = y_begin; y < y_end; ++y) {
    float* out = disparity->ptr<float>(y);
    const bool sampled = with_stats && y % kSampleRows == 0;
    // Each pixel's whole-pixel shift, or kNoShift where it is not refined. Taken before the
    // row changes: a run reads only pixels that no earlier run wrote.
    for (int x = r; x < W - r; ++x) {  // without branches (holes and edges are frequent)
      const bool valid = Usable(out[x]);
      const int k = WholePixel(valid ? out[x] : 0.0f);
      keys[x] = valid & Inside(x, k) ? k : kNoShift;
    }
    // Pixel i, index j of the run at shift k, one at a time.
    auto decide = [&](int i, int k, std::size_t j) {
      float t = columns->t[j], residual = columns->residual[j], var = columns->var[j];
      int ki = k;
      if (!(var >= n * n)) return;  // Fraction's test: var(Δ) < 1 grey level²
      // Outside [0, 1] the least residual lies in the neighbouring interval (where the fit was
      // pulled to the whole pixel from the other side): solve there once.
      if (t < 0.0f || t > 1.0f) {
        ki += t < 0.0f ? -1 : 1;
        if (!Inside(i, ki) || !Fraction(Window(i, y, ki), n, &t, &residual, &var)) return;
        t = std::clamp(t, 0.0f, 1.0f);
      }
      ++windows;
      if (sampled) {
        Count(residual * per_residual, columns->noise.data());  // Σ(e(t) − ē(t))² / (N − 2)
        Count(var * per_var, columns->gradient.data());         // var(Δ)
      }
      if (!(residual <= max_sigma2 * var)) return;  // the window cannot tell: the fit stays
      // A window that fits well enough for max_far2 is trusted over the cost fit even a pixel
      // or more away from it (the semi-global sum smooths over what it cannot match, as the
      // plateau of a saturated painted line, and lands a whole pixel off there); the two
      // solves reach only the intervals beside ⌊fit⌋, so the result stays within two pixels.
      const float refined = static_cast<float>(ki) + t;
      if (std::abs(refined - out[i]) > 0.5f && !(residual <= max_far2 * var)) return;
      out[i] = refined;
      ++refined_count;
    };
    int x = r;
    while (x < W - r) {
      // A run of valid pixels with one whole-pixel shift k: their windows are summed from the
      // run's column sums.
      const int k = keys[x];
      if (k == kNoShift) {
        ++x;
        continue;
      }
      int end = x + 1;
      while (end < W - r && keys[end] == k)
        ++end;
      ColumnSums(b.left, b.right, y, r, x - r, end + r, k, Columns(columns));
      RunFractions(Columns(columns), end - x, 2 * r + 1, n, columns->t.data(),
                   columns->residual.data(), columns->var.data());
      // Eight at a time where the row is not sampled for the statistics; the run's last
      // count % 8 pixels and the second solves one at a time.
      std::size_t scalar_from = 0;
      const auto count = static_cast<std::size_t>(end - x);
      if (!sampled) {
        scalar_from = count & ~std::size_t{7};
        RunDecide(columns->t.data(), columns->residual.data(), columns->var.data(), end - x, n, k,
                  max_sigma2, max_far2, out + x, columns->neighbour.data(), &windows,
                  &refined_count);
        for (std::size_t j = 0; j < scalar_from; ++j)
          if (columns->neighbour[j] != 0) decide(x + static_cast<int>(j), k, j);
      }
      for (std::size_t j = scalar_from; j < count; ++j)
        decide(x + static_cast<int>(j), k, j);
      x = end;
    }
  }
  columns->windows = windows;
  columns->refined = refined_count;
}

}  // namespace

Status RefineDisparity(const cv::Mat& left, const cv::Mat& right, const RefineOptions& options,
                       RefineBuffers* b, cv::Mat* disparity, RefineStats* stats) {
  PALACE_RETURN_IF_ERROR(ValidateRefineOptions(options));
  if (stats != nullptr) *stats = RefineStats{};
  if (options.window_px == 0) return Status::Ok();
  if (left.empty() || right.empty() || left.type() != CV_8UC1 || right.type() != CV_8UC1 ||
      left.size() != right.size())
    return MakeError(ErrorCode::kInvalidArgument,
                     "sub-pixel refinement: needs two 8-bit grey images of one size");
  if (disparity == nullptr || disparity->type() != CV_32FC1 || disparity->size() != left.size())
    return MakeError(ErrorCode::kInvalidArgument,
                     "sub-pixel refinement: the disparity must be float, of the images' size");
  const int W = left.cols, H = left.rows, r = options.window_px / 2;
  const auto n = static_cast<float>((2 * r + 1) * (2 * r + 1));
  // σ_t² ≤ max² ⇔ residual ≤ max²·(N − 2)·var.
  const auto max_sigma2 =
      static_cast<float>(options.max_sigma_px * options.max_sigma_px) * (n - 2.0f);
  const auto max_far2 =
      static_cast<float>(options.max_sigma_far_px * options.max_sigma_far_px) * (n - 2.0f);
  PadImages(left, right, b);
  const int bands = std::clamp(options.threads, 1, std::max(1, (H - 2 * r) / 16));
  PrepareBands(W, r, bands, stats != nullptr, b);
  const RowRefiner refiner{*b, disparity, W, r, n, max_sigma2, max_far2, stats != nullptr};
  const int rows = H - 2 * r;
  auto band = [&](int i) {
    refiner.Rows(r + rows * i / bands, r + rows * (i + 1) / bands,
                 &b->bands[static_cast<std::size_t>(i)]);
  };
  b->threads.Run(bands, band);
  if (stats != nullptr) *stats = Summarise(b, bands, n);
  return Status::Ok();
}

}  // namespace palace::stereo
