// The verdict on one landing-site answer against the truth (docs/campaign.md, "Outcomes"):
// what the SLAD campaign counts, and what a mission campaign counts the same way.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "palace/core/expected.hpp"
#include "palace/eval/outcome.hpp"
#include "palace/sim/landing_truth.hpp"

namespace palace::eval {

struct TrialVerdict {
  Outcome outcome = Outcome::kError;
  // The truth's distance to hazard at the site's cell: none when no site was chosen, the
  // site is off the grid, or the grid holds no hazard (+inf).
  std::optional<double> site_clearance_m;
};

// site_ne_m: the chosen site (inertial north-east metres), none for "no safe site".
// truth_safe_visible: some safe site was in full view (BestVisibleSafeSite found one).
//   a site on a safe truth cell                 success
//   a site on an unsafe cell or off the grid    false_positive
//   no site, a safe site in full view           false_negative
//   no site, none in full view                  success (a correct "no safe site")
// Errors: truth maps that are not the grid's (safe CV_8UC1, distance CV_32FC1, cells²).
Expected<TrialVerdict> JudgeTrial(const sim::LandingTruth& truth,
                                  const std::optional<Eigen::Vector2d>& site_ne_m,
                                  bool truth_safe_visible);

}  // namespace palace::eval
