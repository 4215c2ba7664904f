// The contact sheet of a tracked sequence (thesis Figs. 4.24, 5.6): every Nth left image, half
// size, with an X on the tracked pixel and a ring on the true one.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace palace::tools {

struct SheetMark {
  bool has_pixel = false;
  Eigen::Vector2d pixel{0, 0};  // tracked, full-size image px
  bool has_true_pixel = false;
  Eigen::Vector2d true_pixel{0, 0};
  std::string label;  // "frame 120  t 12.0 s  tracking"
  bool warn = false;  // coasting, lost or no estimate: drawn in red
};

class ContactSheet {
 public:
  // A tile of grey (CV_8UC1) with its marks.
  void Add(const cv::Mat& grey, const SheetMark& mark);
  // The tiles in rows of `columns` (BGR); empty when none were added.
  cv::Mat Compose(int columns = 5) const;
  int tiles() const { return static_cast<int>(m_tiles.size()); }

 private:
  std::vector<cv::Mat> m_tiles;
};

}  // namespace palace::tools
