#include "track/contact_sheet.hpp"

#include <opencv2/imgproc.hpp>

namespace palace::tools {
namespace {

constexpr double kTileScale = 0.5;

cv::Point TilePoint(const Eigen::Vector2d& px) {
  // Pixel centres (docs/conventions.md) scale about the image's corner at (−½, −½).
  return cv::Point(static_cast<int>(std::lround((px.x() + 0.5) * kTileScale - 0.5)),
                   static_cast<int>(std::lround((px.y() + 0.5) * kTileScale - 0.5)));
}

}  // namespace

void ContactSheet::Add(const cv::Mat& grey, const SheetMark& mark) {
  cv::Mat small, tile;
  cv::resize(grey, small, cv::Size(), kTileScale, kTileScale, cv::INTER_AREA);
  cv::cvtColor(small, tile, cv::COLOR_GRAY2BGR);
  if (mark.has_true_pixel)
    cv::circle(tile, TilePoint(mark.true_pixel), 7, cv::Scalar(255, 255, 0), 1, cv::LINE_AA);
  if (mark.has_pixel) {
    const cv::Scalar colour = mark.warn ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 255, 0);
    cv::drawMarker(tile, TilePoint(mark.pixel), cv::Scalar(0, 0, 0), cv::MARKER_TILTED_CROSS, 15,
                   3);
    cv::drawMarker(tile, TilePoint(mark.pixel), colour, cv::MARKER_TILTED_CROSS, 15, 1);
  }
  cv::rectangle(tile, cv::Rect(0, 0, tile.cols, 16), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(tile, mark.label, cv::Point(3, 12), cv::FONT_HERSHEY_SIMPLEX, 0.38,
              mark.warn ? cv::Scalar(80, 80, 255) : cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  m_tiles.push_back(tile);
}

cv::Mat ContactSheet::Compose(int columns) const {
  if (m_tiles.empty()) return {};
  const int w = m_tiles.front().cols, h = m_tiles.front().rows;
  const int n = static_cast<int>(m_tiles.size());
  const int cols = std::min(columns, n), rows = (n + cols - 1) / cols;
  cv::Mat sheet(rows * (h + 2), cols * (w + 2), CV_8UC3, cv::Scalar(40, 40, 40));
  for (int i = 0; i < n; ++i) {
    const cv::Mat& t = m_tiles[static_cast<std::size_t>(i)];
    if (t.cols != w || t.rows != h) continue;  // (sizes are checked before: never)
    t.copyTo(sheet(cv::Rect((i % cols) * (w + 2) + 1, (i / cols) * (h + 2) + 1, w, h)));
  }
  return sheet;
}

}  // namespace palace::tools
