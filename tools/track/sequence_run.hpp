// palace_track --sequence: the feature tracker and the monocular position estimator run over a
// palace_render sequence as they would fly (thesis §2.2, §2.3, §3.4), against its truth.
//
// Time is simulated by events: image i arrives at its exposure time t_i, the laser with it, and
// attitude sample k (frames.csv's poses, slerped between frames to a 100 Hz AHRS-like stream)
// arrives at t_k + attitude_delay_s, keeping its source stamp t_k. Synchronised, a frame is tracked
// and estimated once the attitude at its exposure time has arrived (the cure of §3.4: the delay
// costs latency, not accuracy). Unsynchronised (--no-sync), each frame is processed on arrival
// with the newest attitude there is (the original system's failure).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/mpe/monocular_estimator.hpp"
#include "palace/track/feature_tracker.hpp"
#include "track/frames_csv.hpp"

namespace palace::tools {

struct SequenceRunOptions {
  std::filesystem::path dir;  // palace_render -o DIR of a --trajectory run
  double attitude_delay_s = 0;
  // The attitude stream's rate (the frames' samples slerped between, 0: the frames' alone).
  double attitude_rate_hz = 100;
  bool synchronise = true;
  // Open loop: the true pixel (frames.csv track_u, track_v) is fed to MPE; no tracker.
  bool true_pixel = false;
  track::TrackerOptions tracker;
  bool progress = true;
  int sheet_every = 0;  // contact sheet: every Nth frame (0: about 20 tiles)
};

// One processed frame.
struct SequenceFrame {
  FrameRow row;
  std::string file;  // the left image, relative to the sequence folder
  bool has_pixel = false;
  Eigen::Vector2d pixel{0, 0};
  double coherence = 0;
  std::string state;   // "initial", track::ToString(...), or "truth" (open loop)
  std::string status;  // "ok", mpe::ToString(status), "feature lost", "no landing point"
  std::string flag;    // ';'-separated: coasting, reacquired, laser_rejected
  mpe::MpeEstimate estimate;
  double track_ms = 0;  // the tracker's Update, images in memory
  bool timed = false;
};

struct SequenceRun {
  std::vector<SequenceFrame> frames;
  int landing_point_frame = -1;
  int attitude_samples = 0;  // in the stream
  cv::Mat contact_sheet;     // BGR
};

// Errors name the input: the folder, frames.csv (line and column), a model, an image (size,
// unreadable), the first frame's feature (no texture: the best eigenvalue), no true position or
// pixel in the first frame, no frame that could place the landing point.
Expected<SequenceRun> RunSequence(const SequenceRunOptions& options);

}  // namespace palace::tools
