#include "palace/stereo/disparity_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>

namespace palace::stereo {
namespace {

// The disparity axis is stored reversed, k = D − 1 − d, so that for a left pixel x the right
// pixels x − d are the contiguous run Rp[x + 1 + k] of the right row padded with D bytes on the
// left: every inner loop below runs over contiguous k and vectorises. target_clones builds an
// AVX-512 (Ice Lake: vector popcount), an AVX2 and a baseline (SSE2) version of each kernel and
// picks one at load time.
#define PALACE_VECTOR_KERNEL \
  __attribute__((target_clones("arch=icelake-server", "avx2", "default")))

// colsum[x·D + k] ± |L[x] − Rp[x + 1 + k]| for one image row.
PALACE_VECTOR_KERNEL void AccumulateRow(std::uint16_t* __restrict colsum,
                                        const std::uint8_t* __restrict left,
                                        const std::uint8_t* __restrict right_padded, int width,
                                        int D, bool add) {
  for (int x = 0; x < width; ++x) {
    std::uint16_t* __restrict c = colsum + static_cast<std::ptrdiff_t>(x) * D;
    const std::uint8_t* __restrict r = right_padded + x + 1;
    const int l = left[x];
    if (add) {
      for (int k = 0; k < D; ++k)
        c[k] = static_cast<std::uint16_t>(c[k] + std::abs(l - r[k]));
    } else {
      for (int k = 0; k < D; ++k)
        c[k] = static_cast<std::uint16_t>(c[k] - std::abs(l - r[k]));
    }
  }
}

// colsum[x·D + k] ± popcount(L[x] ^ Rp[x + 1 + k]) for one row of census signatures.
PALACE_VECTOR_KERNEL void AccumulateCensusRow(std::uint16_t* __restrict colsum,
                                              const std::uint32_t* __restrict left,
                                              const std::uint32_t* __restrict right_padded,
                                              int width, int D, bool add) {
  for (int x = 0; x < width; ++x) {
    std::uint16_t* __restrict c = colsum + static_cast<std::ptrdiff_t>(x) * D;
    const std::uint32_t* __restrict r = right_padded + x + 1;
    const std::uint32_t l = left[x];
    if (add) {
      for (int k = 0; k < D; ++k)
        c[k] = static_cast<std::uint16_t>(c[k] + __builtin_popcount(l ^ r[k]));
    } else {
      for (int k = 0; k < D; ++k)
        c[k] = static_cast<std::uint16_t>(c[k] - __builtin_popcount(l ^ r[k]));
    }
  }
}

// 5×5 census signatures (24 bits: neighbour darker than the centre), borders replicated.
// padded: scratch, reused across calls.
void Census5x5(const cv::Mat& grey, cv::Mat* padded_buffer, cv::Mat* codes) {
  cv::copyMakeBorder(grey, *padded_buffer, 2, 2, 2, 2, cv::BORDER_REPLICATE);
  const cv::Mat& padded = *padded_buffer;
  codes->create(grey.size(), CV_32SC1);
  for (int y = 0; y < grey.rows; ++y) {
    std::uint32_t* out = codes->ptr<std::uint32_t>(y);
    for (int x = 0; x < grey.cols; ++x) {
      const std::uint8_t centre = padded.at<std::uint8_t>(y + 2, x + 2);
      std::uint32_t code = 0;
      for (int dy = 0; dy < 5; ++dy) {
        const std::uint8_t* row = padded.ptr<std::uint8_t>(y + dy) + x;
        for (int dx = 0; dx < 5; ++dx) {
          if (dy == 2 && dx == 2) continue;
          code = (code << 1) | (row[dx] < centre ? 1u : 0u);
        }
      }
      out[x] = code;
    }
  }
}

// Window sums along the row: cost[x] = Σ colsum[x − r … x + r] for r ≤ x < width − r.
PALACE_VECTOR_KERNEL void WindowSums(const std::uint16_t* __restrict colsum, int width, int D,
                                     int r, std::uint16_t* __restrict cost) {
  std::uint16_t* __restrict first = cost + static_cast<std::ptrdiff_t>(r) * D;
  for (int k = 0; k < D; ++k)
    first[k] = 0;
  for (int x = 0; x <= 2 * r; ++x) {
    const std::uint16_t* __restrict c = colsum + static_cast<std::ptrdiff_t>(x) * D;
    for (int k = 0; k < D; ++k)
      first[k] = static_cast<std::uint16_t>(first[k] + c[k]);
  }
  for (int x = r + 1; x < width - r; ++x) {
    const std::uint16_t* __restrict prev = cost + static_cast<std::ptrdiff_t>(x - 1) * D;
    const std::uint16_t* __restrict add = colsum + static_cast<std::ptrdiff_t>(x + r) * D;
    const std::uint16_t* __restrict sub = colsum + static_cast<std::ptrdiff_t>(x - r - 1) * D;
    std::uint16_t* __restrict out = cost + static_cast<std::ptrdiff_t>(x) * D;
    for (int k = 0; k < D; ++k)
      out[k] = static_cast<std::uint16_t>(prev[k] + add[k] - sub[k]);
  }
}

// The right image's best match for every right pixel, as (cost << 8) | d, from the left costs.
PALACE_VECTOR_KERNEL void RightBest(const std::uint16_t* __restrict cost, int width, int D, int r,
                                    std::uint32_t* __restrict right_best) {
  for (int x = 0; x < width; ++x)
    right_best[x] = 0xffffffffu;
  for (int x = r; x < width - r; ++x) {
    const int k_min = std::max(0, D - 1 - (x - r));
    const std::uint16_t* __restrict c = cost + static_cast<std::ptrdiff_t>(x) * D;
    std::uint32_t* __restrict rb = right_best + (x - D + 1);
    for (int k = k_min; k < D; ++k) {
      const std::uint32_t packed =
          (static_cast<std::uint32_t>(c[k]) << 8) | static_cast<std::uint32_t>(D - 1 - k);
      rb[k] = std::min(rb[k], packed);
    }
  }
}

// Per pixel of the row: the best k (lowest cost; packed (cost << 8) | k so one vector min gives
// both, lowest k on ties) and the best cost at least two disparities away from it, for the
// uniqueness test.
PALACE_VECTOR_KERNEL void WinnerTakeAll(const std::uint16_t* __restrict cost, int width, int D,
                                        int r, std::int32_t* __restrict best_k,
                                        std::uint32_t* __restrict best,
                                        std::uint32_t* __restrict second) {
  for (int x = r; x < width - r; ++x) {
    const int k_min = std::max(0, D - 1 - (x - r));
    const std::uint16_t* __restrict c = cost + static_cast<std::ptrdiff_t>(x) * D;
    std::uint32_t packed_min = 0xffffffffu;
    for (int k = k_min; k < D; ++k)
      packed_min = std::min(
          packed_min, (static_cast<std::uint32_t>(c[k]) << 8) | static_cast<std::uint32_t>(k));
    const int bk = static_cast<int>(packed_min & 0xffu);
    std::uint32_t runner_up = 0xffffffffu;
    for (int k = k_min; k < D; ++k) {
      const std::uint32_t v = (k >= bk - 1 && k <= bk + 1) ? 0xffffffffu : c[k];
      runner_up = std::min(runner_up, v);
    }
    best_k[x] = bk;
    best[x] = packed_min >> 8;
    second[x] = runner_up;
  }
}

// One step of a semi-global path at one pixel (all k): out = C + min(prev[k], prev[k ± 1] + p1,
// min(prev) + p2) − min(prev). Costs stay below 2^14, so the sums never wrap.
inline void PathStep(const std::uint16_t* __restrict C, const std::uint16_t* __restrict prev,
                     std::uint16_t* __restrict out, int D, std::uint16_t p1, std::uint16_t p2) {
  std::uint16_t m = 0xffff;
  for (int k = 0; k < D; ++k)
    m = std::min(m, prev[k]);
  const std::uint16_t jump = static_cast<std::uint16_t>(m + p2);
  auto value = [&](std::uint16_t a, std::uint16_t b, std::uint16_t c) {
    return static_cast<std::uint16_t>(std::min(std::min(a, static_cast<std::uint16_t>(b + p1)),
                                               std::min(static_cast<std::uint16_t>(c + p1), jump)) -
                                      m);
  };
  out[0] = static_cast<std::uint16_t>(C[0] + value(prev[0], prev[1], prev[1]));
  for (int k = 1; k < D - 1; ++k)
    out[k] = static_cast<std::uint16_t>(C[k] + value(prev[k], prev[k - 1], prev[k + 1]));
  out[D - 1] = static_cast<std::uint16_t>(C[D - 1] + value(prev[D - 1], prev[D - 2], prev[D - 2]));
}

// The five semi-global paths of one row (left→right, right→left, and from the row above:
// straight down and the two diagonals), summed into path_sum over x ∈ [x0, x1).
// top_down holds the previous row's top→bottom costs (first_row: none yet).
PALACE_VECTOR_KERNEL void AggregateRow(const std::uint16_t* __restrict cost, int D, int x0, int x1,
                                       std::uint16_t p1, std::uint16_t p2, bool first_row,
                                       std::uint16_t* __restrict top_down,
                                       std::uint16_t* __restrict top_left,
                                       std::uint16_t* __restrict top_right,
                                       std::uint16_t* __restrict scratch,
                                       std::uint16_t* __restrict path_sum) {
  auto at = [D](std::uint16_t* base, int x) { return base + static_cast<std::ptrdiff_t>(x) * D; };
  auto cat = [D](const std::uint16_t* base, int x) {
    return base + static_cast<std::ptrdiff_t>(x) * D;
  };
  // Left → right, straight into path_sum.
  std::copy_n(cat(cost, x0), D, at(path_sum, x0));
  for (int x = x0 + 1; x < x1; ++x)
    PathStep(cat(cost, x), at(path_sum, x - 1), at(path_sum, x), D, p1, p2);
  // Right → left, two scratch vectors.
  std::uint16_t* prev = scratch;
  std::uint16_t* cur = scratch + D;
  std::copy_n(cat(cost, x1 - 1), D, prev);
  for (int k = 0; k < D; ++k)
    at(path_sum, x1 - 1)[k] = static_cast<std::uint16_t>(at(path_sum, x1 - 1)[k] + prev[k]);
  for (int x = x1 - 2; x >= x0; --x) {
    PathStep(cat(cost, x), prev, cur, D, p1, p2);
    std::uint16_t* s = at(path_sum, x);
    for (int k = 0; k < D; ++k)
      s[k] = static_cast<std::uint16_t>(s[k] + cur[k]);
    std::swap(prev, cur);
  }
  // Top → bottom, from the previous row at the same x.
  for (int x = x0; x < x1; ++x) {
    std::uint16_t* t = at(top_down, x);
    if (first_row) {
      std::copy_n(cat(cost, x), D, t);
    } else {
      PathStep(cat(cost, x), t, cur, D, p1, p2);
      std::copy_n(cur, D, t);
    }
    std::uint16_t* s = at(path_sum, x);
    for (int k = 0; k < D; ++k)
      s[k] = static_cast<std::uint16_t>(s[k] + t[k]);
  }
  // The two diagonals from the previous row: top-left (from x − 1, so x runs down and the
  // previous row's x − 1 is still unread-over) and top-right (from x + 1, x runs up).
  for (int x = x1 - 1; x >= x0; --x) {
    std::uint16_t* t = at(top_left, x);
    if (first_row || x == x0) {
      std::copy_n(cat(cost, x), D, t);
    } else {
      PathStep(cat(cost, x), at(top_left, x - 1), cur, D, p1, p2);
      std::copy_n(cur, D, t);
    }
    std::uint16_t* s = at(path_sum, x);
    for (int k = 0; k < D; ++k)
      s[k] = static_cast<std::uint16_t>(s[k] + t[k]);
  }
  for (int x = x0; x < x1; ++x) {
    std::uint16_t* t = at(top_right, x);
    if (first_row || x == x1 - 1) {
      std::copy_n(cat(cost, x), D, t);
    } else {
      PathStep(cat(cost, x), at(top_right, x + 1), cur, D, p1, p2);
      std::copy_n(cur, D, t);
    }
    std::uint16_t* s = at(path_sum, x);
    for (int k = 0; k < D; ++k)
      s[k] = static_cast<std::uint16_t>(s[k] + t[k]);
  }
}

}  // namespace

Status ValidateMatchOptions(const MatchOptions& o) {
  auto fail = [](const std::string& m) {
    return MakeError(ErrorCode::kInvalidArgument, "disparity: " + m);
  };
  if (o.max_disparity < 16 || o.max_disparity > 256 || o.max_disparity % 16 != 0)
    return fail("max disparity must be a multiple of 16 in [16, 256], got " +
                std::to_string(o.max_disparity));
  if (o.window_px < 3 || o.window_px > 15 || o.window_px % 2 == 0)
    return fail("window must be odd, 3..15 px, got " + std::to_string(o.window_px));
  if (o.uniqueness_pct < 0 || o.uniqueness_pct > 100) return fail("uniqueness must be 0..100 %");
  if (o.texture_threshold < 0 || o.texture_threshold > 127)
    return fail("texture threshold must be 0..127");
  if (o.speckle_window_px < 0 || !(o.speckle_range_px >= 0))
    return fail("speckle window and range must be >= 0");
  if (o.threads < 1 || o.threads > 64) return fail("threads must be 1..64");
  if (o.p1 < 0 || o.p2 < 0 || o.p1 > 4000 || o.p2 > 4000 || (o.p2 > 0 && o.p2 < o.p1))
    return fail("semi-global penalties must satisfy 0 <= p1 <= p2 <= 4000");
  return Status::Ok();
}

Expected<DisparityMatcher> DisparityMatcher::Create(const MatchOptions& options) {
  PALACE_RETURN_IF_ERROR(ValidateMatchOptions(options));
  DisparityMatcher m;
  m.m_options = options;
  return m;
}

void DisparityMatcher::ComputeBand(const cv::Mat& left, const cv::Mat& right, int y_begin,
                                   int y_end, BandBuffers* b, cv::Mat* disparity) const {
  const int W = left.cols, D = m_options.max_disparity, r = m_options.window_px / 2;
  const int n2 = (2 * r + 1) * (2 * r + 1);
  const bool semi_global = m_options.mode == MatchMode::kSemiGlobal;
  const bool census_cost = m_options.cost == MatchCost::kCensus;
  const auto p1 =
      static_cast<std::uint16_t>(m_options.p1 > 0 ? m_options.p1 : (census_cost ? 2 : 8) * n2);
  const auto p2 =
      static_cast<std::uint16_t>(m_options.p2 > 0 ? m_options.p2 : (census_cost ? 16 : 32) * n2);
  // Disparities reaching past the right image's left edge: a cost no match beats.
  const auto outside =
      static_cast<std::uint16_t>((m_options.cost == MatchCost::kCensus ? 24 : 64) * n2);
  std::uint16_t* colsum = b->colsum.data();
  std::uint16_t* cost = b->cost.data();
  std::uint32_t* right_best = b->right_best.data();
  // What the decisions below are taken on: the window costs, or their semi-global sum.
  const std::uint16_t* score = semi_global ? b->path_sum.data() : cost;
  std::vector<std::uint8_t>& padded = b->padded_row;
  std::vector<std::int32_t>& best_k_row = b->best_k;
  std::vector<std::uint32_t>& best_row = b->best;
  std::vector<std::uint32_t>& second_row = b->second;
  const bool census = m_options.cost == MatchCost::kCensus;
  std::vector<std::uint32_t>& census_padded = b->census_row;
  auto accumulate = [&](int y, bool add) {
    if (census) {
      std::copy_n(m_census[1].ptr<std::uint32_t>(y), W, census_padded.data() + D);
      AccumulateCensusRow(colsum, m_census[0].ptr<std::uint32_t>(y), census_padded.data(), W, D,
                          add);
    } else {
      std::copy_n(right.ptr<std::uint8_t>(y), W, padded.data() + D);
      AccumulateRow(colsum, left.ptr<std::uint8_t>(y), padded.data(), W, D, add);
    }
  };
  std::fill(b->colsum.begin(), b->colsum.end(), 0);
  for (int y = y_begin - r; y <= y_begin + r; ++y)
    accumulate(y, true);
  const float threshold_sum = static_cast<float>(m_options.texture_threshold) *
                              static_cast<float>((2 * r + 1) * (2 * r + 1));
  const std::uint32_t u = static_cast<std::uint32_t>(100 + m_options.uniqueness_pct);
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  for (int y = y_begin; y < y_end; ++y) {
    if (y > y_begin) {
      accumulate(y + r, true);
      accumulate(y - r - 1, false);
    }
    WindowSums(colsum, W, D, r, cost);
    if (semi_global) {
      for (int x = r; x < std::min(W - r, D - 1 + r); ++x)
        std::fill_n(cost + static_cast<std::ptrdiff_t>(x) * D, D - 1 - (x - r), outside);
      AggregateRow(cost, D, r, W - r, p1, p2, y == y_begin, b->top_down.data(), b->top_left.data(),
                   b->top_right.data(), b->scratch.data(), b->path_sum.data());
    }
    if (m_options.lr_max_diff_px >= 0) RightBest(score, W, D, r, right_best);
    float* out = disparity->ptr<float>(y);
    const float* texture = m_texture.ptr<float>(y);
    for (int x = 0; x < W; ++x)
      out[x] = kNan;
    WinnerTakeAll(score, W, D, r, best_k_row.data(), best_row.data(), second_row.data());
    for (int x = r; x < W - r; ++x) {
      if (texture[x] < threshold_sum) continue;
      const int k_min = std::max(0, D - 1 - (x - r));
      const int best_k = best_k_row[static_cast<std::size_t>(x)];
      const std::uint32_t best = best_row[static_cast<std::size_t>(x)];
      const std::uint32_t second = second_row[static_cast<std::size_t>(x)];
      if (second * 100u <= best * u) continue;  // not unique
      const int d = D - 1 - best_k;
      if (m_options.lr_max_diff_px >= 0) {
        const int dr = static_cast<int>(right_best[x - d] & 0xffu);
        if (std::abs(dr - d) > m_options.lr_max_diff_px) continue;
      }
      float sub = 0;
      if (best_k > k_min && best_k < D - 1) {
        // Equiangular (V) fit of the three decision costs around the minimum; on this data it
        // beats a parabola for the semi-global sum too (less pixel locking, measured on the
        // rendered range test). c(d − 1) is at k + 1, c(d + 1) at k − 1.
        const std::uint16_t* c = score + static_cast<std::ptrdiff_t>(x) * D;
        const float cm = c[best_k + 1], c0 = c[best_k], cp = c[best_k - 1];
        const float denom = 2.0f * (std::max(cm, cp) - c0);
        if (denom > 0) sub = (cm - cp) / denom;
      }
      out[x] = static_cast<float>(d) + sub;
    }
  }
}

Status DisparityMatcher::Compute(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity,
                                 const cv::Mat* left_raw, const cv::Mat* right_raw) {
  if (left.empty() || right.empty())
    return MakeError(ErrorCode::kInvalidArgument, "disparity: an image is empty");
  if (left.type() != CV_8UC1 || right.type() != CV_8UC1)
    return MakeError(ErrorCode::kInvalidArgument, "disparity: images must be 8-bit grey");
  if (left.size() != right.size())
    return MakeError(ErrorCode::kInvalidArgument,
                     "disparity: left is " + std::to_string(left.cols) + "x" +
                         std::to_string(left.rows) + ", right " + std::to_string(right.cols) + "x" +
                         std::to_string(right.rows));
  const int W = left.cols, H = left.rows, D = m_options.max_disparity;
  const int r = m_options.window_px / 2;
  if (W < 2 * r + 2 || H < 2 * r + 2)
    return MakeError(ErrorCode::kInvalidArgument, "disparity: images smaller than the window");
  disparity->create(H, W, CV_32FC1);
  disparity->setTo(std::numeric_limits<float>::quiet_NaN());
  if (m_options.cost == MatchCost::kCensus) {
    if (left_raw == nullptr || right_raw == nullptr || left_raw->size() != left.size() ||
        right_raw->size() != left.size() || left_raw->type() != CV_8UC1 ||
        right_raw->type() != CV_8UC1)
      return MakeError(ErrorCode::kInvalidArgument,
                       "disparity: the census cost needs the raw 8-bit images too");
    Census5x5(*left_raw, &m_census_border, &m_census[0]);
    Census5x5(*right_raw, &m_census_border, &m_census[1]);
  }
  // Texture: window sum of |response − 128|.
  cv::absdiff(left, cv::Scalar(128), m_magnitude);
  cv::boxFilter(m_magnitude, m_texture, CV_32F, cv::Size(2 * r + 1, 2 * r + 1), cv::Point(-1, -1),
                false, cv::BORDER_REPLICATE);

  const int bands = std::min(m_options.threads, std::max(1, (H - 2 * r) / 16));
  const auto row_values = static_cast<std::size_t>(W) * static_cast<std::size_t>(D);
  m_bands.resize(static_cast<std::size_t>(bands));
  for (BandBuffers& bb : m_bands) {
    bb.colsum.resize(row_values);
    bb.cost.resize(row_values);
    bb.right_best.resize(static_cast<std::size_t>(W + D));
    // Padded rows: D leading zeros, never written (only [D, D + W) is copied into).
    bb.padded_row.assign(static_cast<std::size_t>(W + D + 1), 0);
    bb.best_k.resize(static_cast<std::size_t>(W));
    bb.best.resize(static_cast<std::size_t>(W));
    bb.second.resize(static_cast<std::size_t>(W));
    if (m_options.cost == MatchCost::kCensus)
      bb.census_row.assign(static_cast<std::size_t>(W + D + 1), 0);
    if (m_options.mode == MatchMode::kSemiGlobal) {
      bb.path_sum.resize(row_values);
      bb.top_down.resize(row_values);
      bb.top_left.resize(row_values);
      bb.top_right.resize(row_values);
      bb.scratch.resize(2 * static_cast<std::size_t>(D));
    }
  }
  auto band = [&](int b) {
    const int rows = H - 2 * r;
    const int y0 = r + rows * b / bands, y1 = r + rows * (b + 1) / bands;
    const auto i = static_cast<std::size_t>(b);
    ComputeBand(left, right, y0, y1, &m_bands[i], disparity);
  };
  if (bands == 1) {
    band(0);
  } else {
    std::vector<std::thread> workers;
    for (int b = 1; b < bands; ++b)
      workers.emplace_back(band, b);
    band(0);
    for (auto& t : workers)
      t.join();
  }

  if (m_options.speckle_window_px > 0) {
    // OpenCV's speckle filter on fixed-point disparity (× 16), invalid = −16.
    m_fixed.create(H, W, CV_16SC1);
    for (int y = 0; y < H; ++y) {
      const float* d = disparity->ptr<float>(y);
      short* f = m_fixed.ptr<short>(y);
      for (int x = 0; x < W; ++x)
        f[x] = std::isnan(d[x]) ? short{-16} : static_cast<short>(std::lround(16.0f * d[x]));
    }
    cv::filterSpeckles(m_fixed, -16, m_options.speckle_window_px,
                       std::round(16.0 * m_options.speckle_range_px));
    for (int y = 0; y < H; ++y) {
      float* d = disparity->ptr<float>(y);
      const short* f = m_fixed.ptr<short>(y);
      for (int x = 0; x < W; ++x)
        if (f[x] == -16) d[x] = std::numeric_limits<float>::quiet_NaN();
    }
  }
  return Status::Ok();
}

}  // namespace palace::stereo
