// Links against the installed package and exercises one function of each component.
#include <cstdio>

#include "palace/calib/board.hpp"
#include "palace/camera/cahvor_model.hpp"

int main() {
  const auto model = palace::camera::CahvorModel::FromIntrinsics(
      {500, 500, 320, 240, 0, 0, 0, -0.1, 0}, {}, {640, 480});
  Eigen::Vector2d q;
  if (!model.Project({0.1, 0.2, 2.0}, &q)) return 1;
  auto board = palace::calib::ParseBoardSpec("dots:10x7:0.04");
  if (!board || board->feature_count() != 70) return 1;
  std::printf("palace consumer: %.3f %.3f\n", q.x(), q.y());
  return 0;
}
