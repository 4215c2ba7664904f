#include "palace/stereo/disparity_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "matching_kernels.hpp"

namespace palace::stereo {
namespace {

// The texture test's window sums of |v − 128| over (2r + 1)² pixels, the border replicated (as
// OpenCV's unnormalised box filter of the absolute difference, which it replaces: integer sums,
// so the same floats, but in buffers kept between frames where OpenCV's set up a filter object
// and scratch on the heap at every call).
void TextureSums(const cv::Mat& prefiltered, int r, cv::Mat* sums,
                 std::vector<std::int32_t>* columns, std::vector<std::int32_t>* row) {
  const int H = prefiltered.rows, W = prefiltered.cols;
  sums->create(H, W, CV_32FC1);
  columns->assign(static_cast<std::size_t>(W), 0);
  row->resize(static_cast<std::size_t>(W + 2 * r));
  std::int32_t* col = columns->data();
  auto add_row = [&](int y, int sign) {
    const std::uint8_t* p = prefiltered.ptr<std::uint8_t>(std::clamp(y, 0, H - 1));
    for (int x = 0; x < W; ++x)
      col[x] += sign * std::abs(int{p[x]} - 128);
  };
  for (int y = -r; y <= r; ++y)
    add_row(y, 1);
  for (int y = 0; y < H; ++y) {
    if (y > 0) {
      add_row(y + r, 1);
      add_row(y - r - 1, -1);
    }
    // Along the row: the column sums with the border's columns replicated, then a running sum.
    std::int32_t* ext = row->data();
    for (int j = 0; j < W + 2 * r; ++j)
      ext[j] = col[std::clamp(j - r, 0, W - 1)];
    std::int32_t window = 0;
    for (int j = 0; j < 2 * r; ++j)
      window += ext[j];
    float* out = sums->ptr<float>(y);
    for (int x = 0; x < W; ++x) {
      window += ext[x + 2 * r];
      out[x] = static_cast<float>(window);
      window -= ext[x];
    }
  }
}

// std::lround for |v| < 2³¹ without the library call (a quarter of the time, and vectorised): the
// fraction v − trunc(v) is exact in floats, so halves round away from zero as lround does.
int RoundHalfAway(float v) {
  const int i = static_cast<int>(v);
  const float fraction = v - static_cast<float>(i);
  return i + (fraction >= 0.5f ? 1 : 0) - (fraction <= -0.5f ? 1 : 0);
}

// Row bands. Semi-global paths from above restart at a band's first row, so where the bands
// lie changes the disparities: their layout depends on the image alone, never on the thread
// count, and threads only take bands in turn (any --threads must give the very same
// result, so flight logs replay bit for bit on machines of other core counts). Each band but
// the first starts kWarmUpRows early; those rows carry the paths from above and nothing else, so
// that the band's first rows see nearly what one pass from the image's top would (Middlebury:
// 0.002–0.03 % of pixels differ from one pass, by < 0.6 px, against 0.6–1.0 % and up to 37 px
// without; docs/stereo.md). The window sums are exact from any start. Bands: the most, up to
// kMaxBands and a power of two (so that 2 and 4 threads share them evenly), of at least
// kMinBandRows rows. Two, not four: each warm-up costs about 0.8 of its rows' matching, and four
// bands cost 7 % of a one-thread frame at 640×480 against 2 % for two (2026-12-21). The first
// band, which needs no warm-up, takes kWarmUpRows more rows than the others, so that every band
// is the same work. Block matching has no paths: any split gives the same result, and its bands
// follow the threads.
constexpr int kWarmUpRows = 16, kMaxBands = 2, kMinBandRows = 100;
struct BandLayout {
  int rows = 0, bands = 1, warm_up = 0;
  // First row of band b ∈ [0, bands], counted from the first matched row.
  int Begin(int b) const {
    if (b == 0) return 0;
    const long work = rows + static_cast<long>(bands - 1) * warm_up;
    return static_cast<int>(work * b / bands) - (b - 1) * warm_up;
  }
};
BandLayout MakeBandLayout(int rows, bool semi_global, int threads) {
  BandLayout l;
  l.rows = rows;
  if (!semi_global) {
    l.bands = std::min(threads, std::max(1, rows / 16));
    return l;
  }
  l.warm_up = kWarmUpRows;
  while (l.bands * 2 <= kMaxBands && rows / (l.bands * 2) >= kMinBandRows)
    l.bands *= 2;
  return l;
}

using detail::kPathGuardValue;
using detail::PathStride;

// 5×5 census signatures, borders replicated. padded: scratch, reused across calls.
void Census5x5(const cv::Mat& grey, cv::Mat* padded_buffer, cv::Mat* codes) {
  cv::copyMakeBorder(grey, *padded_buffer, 2, 2, 2, 2, cv::BORDER_REPLICATE);
  codes->create(grey.size(), CV_32SC1);
  for (int y = 0; y < grey.rows; ++y) {
    const std::uint8_t* rows[5];
    for (int dy = 0; dy < 5; ++dy)
      rows[dy] = padded_buffer->ptr<std::uint8_t>(y + dy);
    detail::CensusRow(rows, grey.cols, codes->ptr<std::uint32_t>(y));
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
  if (o.paths != 3 && o.paths != 5)
    return fail("semi-global paths must be 3 or 5, got " + std::to_string(o.paths));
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

void DisparityMatcher::ComputeBand(const cv::Mat& left, const cv::Mat& right, int y_warm,
                                   int y_begin, int y_end, BandBuffers* b,
                                   cv::Mat* disparity) const {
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
  const auto row_values = static_cast<std::size_t>(W) * static_cast<std::size_t>(D);
  // Right-image best matches, indexed from −D (see RightMatches).
  detail::RightMatches right_matches;
  if (m_options.lr_max_diff_px >= 0)
    right_matches = {b->right_cost.data() + D, b->right_d.data() + D};
  // What the decisions below are taken on: the window costs, or their semi-global sum.
  const std::uint16_t* score = semi_global ? b->path_sum.data() : cost;
  std::vector<std::uint8_t>& padded = b->padded_row;
  std::vector<std::int32_t>& best_k_row = b->best_k;
  std::vector<std::uint32_t>& best_row = b->best;
  std::vector<std::uint32_t>& second_row = b->second;
  const bool census = m_options.cost == MatchCost::kCensus;
  std::vector<std::uint32_t>& census_padded = b->census_row;
  // Row y enters the vertical window; its ring slot holds the row leaving it, y − 2r − 1.
  auto enter = [&](int y) {
    std::uint8_t* slot =
        b->cost_ring.data() + static_cast<std::size_t>(y % (2 * r + 1)) * row_values;
    if (census) {
      std::copy_n(m_census[1].ptr<std::uint32_t>(y), W, census_padded.data() + D);
      detail::UpdateCensusColumns(colsum, slot, m_census[0].ptr<std::uint32_t>(y),
                                  census_padded.data(), W, D);
    } else {
      std::copy_n(right.ptr<std::uint8_t>(y), W, padded.data() + D);
      detail::UpdateSadColumns(colsum, slot, left.ptr<std::uint8_t>(y), padded.data(), W, D);
    }
  };
  std::fill(b->colsum.begin(), b->colsum.end(), 0);
  std::fill(b->cost_ring.begin(), b->cost_ring.end(), 0);
  for (int y = y_warm - r; y <= y_warm + r; ++y)
    enter(y);
  detail::SemiGlobalRows sgm{};
  if (semi_global) {
    sgm.top[0] = b->top[0].data();
    sgm.top[1] = b->top[1].data();
    sgm.top_min[0] = b->top_min[0].data();
    sgm.top_min[1] = b->top_min[1].data();
    sgm.horizontal = b->horizontal.data();
    sgm.zero = b->zero.data();
  }
  // Warm-up rows: the paths from above only, so that they reach y_begin nearly as a pass from
  // the image's top row would (window sums are exact at any start and need none).
  for (int y = y_warm; y < y_begin; ++y) {
    if (y > y_warm) enter(y + r);
    detail::WindowSums(colsum, W, D, r, cost);
    for (int x = r; x < std::min(W - r, D - 1 + r); ++x)
      std::fill_n(cost + static_cast<std::ptrdiff_t>(x) * D, D - 1 - (x - r), outside);
    detail::SemiGlobalRow(cost, D, r, W - r, p1, p2, m_options.paths == 5, y == y_warm, &sgm, {},
                          b->path_sum.data(), nullptr, nullptr, nullptr);
  }
  for (int y = y_begin; y < y_end; ++y) {
    if (y > y_warm) enter(y + r);
    detail::WindowSums(colsum, W, D, r, cost);
    if (semi_global) {
      for (int x = r; x < std::min(W - r, D - 1 + r); ++x)
        std::fill_n(cost + static_cast<std::ptrdiff_t>(x) * D, D - 1 - (x - r), outside);
      if (right_matches.cost != nullptr)
        std::fill(b->right_cost.begin(), b->right_cost.end(), std::uint16_t{0xffff});
      detail::SemiGlobalRow(cost, D, r, W - r, p1, p2, m_options.paths == 5, y == y_warm, &sgm,
                            right_matches, b->path_sum.data(), best_k_row.data(), best_row.data(),
                            second_row.data());
    } else {
      detail::WinnerTakeAllRow(cost, W, D, r, best_k_row.data(), best_row.data(),
                               second_row.data());
      if (right_matches.cost != nullptr) {
        std::fill(b->right_cost.begin(), b->right_cost.end(), std::uint16_t{0xffff});
        detail::RightBestRow(cost, W, D, r, right_matches);
      }
    }
    DecideRow(y, score, right_matches.d, *b, disparity);
  }
}

// Row y's disparities from its decision costs (score: the window costs or their semi-global
// sum; right_d: the right image's best matches, indexed from −D, or null): the texture,
// uniqueness and left–right tests, then the sub-pixel fit.
void DisparityMatcher::DecideRow(int y, const std::uint16_t* score, const std::uint16_t* right_d,
                                 const BandBuffers& b, cv::Mat* disparity) const {
  const int W = disparity->cols, D = m_options.max_disparity, r = m_options.window_px / 2;
  const float threshold_sum = static_cast<float>(m_options.texture_threshold) *
                              static_cast<float>((2 * r + 1) * (2 * r + 1));
  const std::uint32_t u = static_cast<std::uint32_t>(100 + m_options.uniqueness_pct);
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<std::int32_t>& best_k_row = b.best_k;
  const std::vector<std::uint32_t>& best_row = b.best;
  const std::vector<std::uint32_t>& second_row = b.second;
  float* out = disparity->ptr<float>(y);
  const float* texture = m_texture.ptr<float>(y);
  for (int x = 0; x < W; ++x)
    out[x] = kNan;
  for (int x = r; x < W - r; ++x) {
    if (texture[x] < threshold_sum) continue;
    const int k_min = std::max(0, D - 1 - (x - r));
    const int best_k = best_k_row[static_cast<std::size_t>(x)];
    const std::uint32_t best = best_row[static_cast<std::size_t>(x)];
    const std::uint32_t second = second_row[static_cast<std::size_t>(x)];
    if (second * 100u <= best * u) continue;  // not unique
    const int d = D - 1 - best_k;
    if (m_options.lr_max_diff_px >= 0) {
      const int dr = right_d[x - d];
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
  for (int y = 0; y < H; ++y)  // not setTo: a scalar setTo allocates at every call
    std::fill_n(disparity->ptr<float>(y), W, std::numeric_limits<float>::quiet_NaN());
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
  TextureSums(left, r, &m_texture, &m_texture_columns, &m_texture_row);

  const int rows = H - 2 * r;
  const bool semi_global = m_options.mode == MatchMode::kSemiGlobal;
  const BandLayout layout = MakeBandLayout(rows, semi_global, m_options.threads);
  const int bands = layout.bands;
  const int workers = std::min(m_options.threads, bands);
  const auto row_values = static_cast<std::size_t>(W) * static_cast<std::size_t>(D);
  m_bands.resize(static_cast<std::size_t>(workers));
  for (BandBuffers& bb : m_bands) {
    bb.colsum.resize(row_values);
    bb.cost.resize(row_values);
    bb.right_cost.resize(static_cast<std::size_t>(W + D));
    bb.right_d.resize(static_cast<std::size_t>(W + D));
    // Padded rows: D leading zeros, never written (only [D, D + W) is copied into).
    bb.padded_row.assign(static_cast<std::size_t>(W + D + 1), 0);
    bb.best_k.resize(static_cast<std::size_t>(W));
    bb.best.resize(static_cast<std::size_t>(W));
    bb.second.resize(static_cast<std::size_t>(W));
    if (m_options.cost == MatchCost::kCensus)
      bb.census_row.assign(static_cast<std::size_t>(W + D + 1), 0);
    bb.cost_ring.resize(static_cast<std::size_t>(2 * r + 1) * row_values);
    if (m_options.mode == MatchMode::kSemiGlobal) {
      // Path rows: guards everywhere, the D costs of each row overwritten as it is computed.
      const auto S = static_cast<std::size_t>(PathStride(D));
      bb.path_sum.resize(row_values);
      for (int i = 0; i < 2; ++i) {
        bb.top[i].assign(static_cast<std::size_t>(W) * 3 * S, kPathGuardValue);
        bb.top_min[i].resize(static_cast<std::size_t>(W) * 3);
      }
      bb.horizontal.assign(2 * S, kPathGuardValue);
      bb.zero.assign(S, 0);
    }
  }
  // Threads only schedule the bands: worker w takes a run of them, each from its own warm-up.
  auto work = [&](int w) {
    for (int b = bands * w / workers; b < bands * (w + 1) / workers; ++b) {
      const int y0 = r + layout.Begin(b), y1 = r + layout.Begin(b + 1);
      const int warm = std::max(r, y0 - layout.warm_up);
      ComputeBand(left, right, warm, y0, y1, &m_bands[static_cast<std::size_t>(w)], disparity);
    }
  };
  m_threads.Run(workers, work);

  if (m_options.speckle_window_px > 0) {
    // OpenCV's speckle filter on fixed-point disparity (× 16), invalid = −16.
    m_fixed.create(H, W, CV_16SC1);
    for (int y = 0; y < H; ++y) {
      const float* d = disparity->ptr<float>(y);
      short* f = m_fixed.ptr<short>(y);
      for (int x = 0; x < W; ++x)
        f[x] = std::isnan(d[x]) ? short{-16} : static_cast<short>(RoundHalfAway(16.0f * d[x]));
    }
    cv::filterSpeckles(m_fixed, -16, m_options.speckle_window_px,
                       std::round(16.0 * m_options.speckle_range_px), m_speckle_buffer);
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
