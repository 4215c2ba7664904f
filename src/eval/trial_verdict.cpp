#include "palace/eval/trial_verdict.hpp"

#include <cmath>

#include "truth_maps.hpp"

namespace palace::eval {

Expected<TrialVerdict> JudgeTrial(const sim::LandingTruth& truth,
                                  const std::optional<Eigen::Vector2d>& site_ne_m,
                                  bool truth_safe_visible) {
  PALACE_RETURN_IF_ERROR(CheckTruthMaps(truth));
  TrialVerdict verdict;
  if (!site_ne_m) {
    verdict.outcome = truth_safe_visible ? Outcome::kFalseNegative : Outcome::kSuccess;
    return verdict;
  }
  int r = 0, c = 0;
  // A site off the grid is judged unsafe: the truth cannot vouch for it (and the grid covers
  // all the camera saw, plus a lander base).
  const bool on_grid = truth.CellAt(*site_ne_m, &r, &c);
  if (on_grid) {
    const double clearance_m = static_cast<double>(truth.distance_to_hazard_m.at<float>(r, c));
    if (std::isfinite(clearance_m)) verdict.site_clearance_m = clearance_m;
  }
  verdict.outcome =
      on_grid && truth.safe.at<unsigned char>(r, c) ? Outcome::kSuccess : Outcome::kFalsePositive;
  return verdict;
}

}  // namespace palace::eval
