// Pictures of one campaign trial, for a person working out why it failed: what the camera saw
// with SLAD's answer, SLAD's six maps, and the truth over the same image.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>

#include "palace/camera/cahvor_model.hpp"
#include "palace/core/expected.hpp"
#include "palace/slad/slad.hpp"
#include "trial_record.hpp"

namespace palace::campaign {

struct TrialPictures {
  cv::Mat rectified_left;  // 8-bit, the image SLAD's pixel refers to
  cv::Mat raw_left;        // 8-bit, the rendered left image the truth is drawn on
  cv::Mat truth_safe_u8;   // raw left's size: 255 safe, 0 unsafe, 128 unknown
  std::optional<Eigen::Vector2d> site_in_raw;  // SLAD's site projected into raw left
  const slad::Slad* slad = nullptr;            // its maps of this trial
  const slad::SladSite* site = nullptr;
  cv::Mat raw_right;                            // 8-bit, the rendered right image
  camera::CahvorModel left_model, right_model;  // the rig's (rig frame), for palace_stereo
  cv::Mat range_m;  // SLAD's input: metres along each rectified pixel's ray
  camera::CahvorModel rectified_left_model;  // the model range_m pairs with (rig frame)
};

// The truth over the camera image: safe cells tinted green, unsafe red, unknown left grey; the
// SLAD site circled (yellow) where it projects.
cv::Mat TruthOverlay(const cv::Mat& raw_left, const cv::Mat& truth_safe_u8,
                     const std::optional<Eigen::Vector2d>& site_in_raw);

// Writes into dir (created): left_site.png (the rectified left with SLAD's "X" or "no safe
// site"), slad_maps.png (Fig. 2.7's six maps, the site circled), truth.png (TruthOverlay),
// range.pfm and left_rect.cahvor (SLAD's input, so that palace_slad can be run on it again with
// the record's attitude), left.png, right.png, left.cahvor and right.cahvor (the stereo's input,
// for palace_stereo) and trial.json (the trial's record). Errors name the file that could
// not be written.
Status WriteTrialPictures(const std::filesystem::path& dir, const TrialPictures& pictures,
                          const TrialRecord& record, double lander_base_m);

}  // namespace palace::campaign
