#include "palace/eval/truth_grid.hpp"

#include <algorithm>

namespace palace::eval {

Expected<sim::TruthGrid> TruthGridFor(const sim::World& world, const cv::Mat& point_ned,
                                      double cell_m, double margin_m, double max_size_m) {
  auto grid = sim::GridCoveringPoints(point_ned, cell_m, margin_m, max_size_m);
  if (!grid) return grid.error();
  // The ground is centred on the origin; the grid's centre may move at most half the ground
  // less half the grid from it along each axis.
  const Eigen::Vector2d half_ground_m = 0.5 * world.ground.size_m;
  grid->size_m = std::min(grid->size_m, 2 * half_ground_m.minCoeff());
  for (int i = 0; i < 2; ++i) {
    const double limit_m = half_ground_m(i) - 0.5 * grid->size_m;
    grid->center_ne_m(i) = std::clamp(grid->center_ne_m(i), -limit_m, limit_m);
  }
  return *grid;
}

}  // namespace palace::eval
