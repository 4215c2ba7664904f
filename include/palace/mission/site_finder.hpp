// Step 5's analysis (thesis §3.3): stereo ranging and SLAD on one stereo pair, in a worker
// thread, so that the 10 Hz loop (tracking, MPE) keeps its deadline while an answer is
// computed (thesis ch. 6). One request at a time; the answer carries the site in the inertial
// frame, placed from the vehicle's navigation position and attitude at the exposure.
#pragma once

#include <Eigen/Core>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <thread>

#include "palace/camera/cahvor_model.hpp"
#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"
#include "palace/core/time.hpp"
#include "palace/slad/slad.hpp"
#include "palace/stereo/stereo_pipeline.hpp"

namespace palace::mission {

// The stereo rig as the flight code knows it: both models in the rig frame, where the rig sits
// on the body, and the camera pitch θc (eq. 2.9).
struct RigGeometry {
  camera::CahvorModel left, right;
  RigidTransform T_body_from_rig;
  double camera_pitch_rad = 0;
};

struct SiteRequest {
  TimeUs exposure_t_us = 0;
  cv::Mat left, right;   // 8-bit grey, the rig's size (copied by Submit)
  EulerAngles attitude;  // at the exposure
  Eigen::Vector3d p_body_inertial_m = Eigen::Vector3d::Zero();  // navigation, at the exposure
  // Steps 8–10's re-verification: a site (NED, the navigation's frame) whose footprint SLAD
  // judges on this picture's maps besides choosing its own best site.
  std::optional<Eigen::Vector3d> check_inertial_m;
};

struct SiteAnswer {
  TimeUs exposure_t_us = 0;
  bool ok = false;  // false: the analysis failed (error says why)
  std::string error;
  slad::SladSite site;   // SLAD's answer (site.found, site.reason)
  bool descend = false;  // "no site" because the ground is too far to judge: descend
  Eigen::Vector3d site_inertial_m = Eigen::Vector3d::Zero();  // found: the site, NED
  Eigen::Vector2d site_left_px = Eigen::Vector2d::Zero();     // found: in the raw left image
  // descend: the roomiest spot SLAD saw (NED), where the closer look is aimed
  std::optional<Eigen::Vector3d> look_inertial_m;
  double stereo_density = 0;
  double compute_ms = 0;  // wall time of stereo + SLAD
  cv::Mat left;           // the left image analysed (the tracker starts on it)
  // SLAD's safe-landing map (Fig. 2.7: BGR, N×N cells, north up, unknown black, the site's
  // footprint circled), with SiteFinderOptions::keep_maps only: for the mission's report.
  cv::Mat safe_landing_map;
  // With a check point: whether SLAD saw at least half of its footprint and margin (a disk of
  // base / 2 + margin: check_seen) and, if so, the distance to the nearest seen hazard there
  // (check_clearance_m, at most the disk's radius) and whether there is none (check_safe).
  bool check_seen = false, check_safe = false;
  double check_clearance_m = 0;
};

struct SiteFinderOptions {
  int pyramid_level = 0;
  int grid_cells = 200;
  double lander_base_m = 3.0;
  double max_slope_rad = 0.2618;  // 15°
  double max_roughness_m = 0.15;
  bool worker_thread = true;  // false: Submit computes at once (tests, campaigns' one core)
  bool keep_maps = false;     // render SLAD's safe-landing map into each answer
};

class SiteFinder {
 public:
  static Expected<std::unique_ptr<SiteFinder>> Create(const RigGeometry& rig,
                                                      const SiteFinderOptions& options);
  ~SiteFinder();
  SiteFinder(const SiteFinder&) = delete;
  SiteFinder& operator=(const SiteFinder&) = delete;

  // Starts an analysis; refused while one is running.
  Status Submit(const SiteRequest& request);
  bool busy() const;
  // The answer, if it is ready (takes it).
  std::optional<SiteAnswer> Poll();
  // Waits up to timeout_ms for the answer (lock-step runs take it at a fixed simulated time).
  std::optional<SiteAnswer> Wait(int timeout_ms);

 private:
  SiteFinder(const RigGeometry& rig, const SiteFinderOptions& options)
      : m_rig(rig), m_options(options) {}
  SiteAnswer Analyse(const SiteRequest& request);
  void JudgeCheckPoint(int row, int col, SiteAnswer* answer) const;
  void WorkerLoop();

  RigGeometry m_rig;
  SiteFinderOptions m_options;
  std::optional<stereo::StereoPipeline> m_pipeline;
  std::optional<slad::Slad> m_slad;
  stereo::StereoResult m_stereo;

  mutable std::mutex m_mutex;
  std::condition_variable m_cv;
  std::optional<SiteRequest> m_job;
  std::optional<SiteAnswer> m_answer;
  bool m_running = false, m_stop = false;
  std::thread m_worker;
};

}  // namespace palace::mission
