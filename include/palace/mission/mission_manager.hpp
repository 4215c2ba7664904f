// The mission manager's logic (thesis ch. 3): the 10 Hz cycle of §3.2.1 over the latest
// inputs, commands and waypoint handling (§3.2.2), and the landing procedure of §3.3 — survey
// at the review viewpoint (eqs. 3.1–3.3), SLAD (in the SiteFinder's worker thread) with the
// outward search spiral (eqs. 3.4–3.5), the tracker and MPE started on the chosen site, the
// switch to vision navigation, the glide-slope steps, the final descent and touchdown; abort to
// the rally point. No bus and no clock: inputs arrive by the On* calls (each stamped at its
// source), Cycle(now) decides, and the caller sends what Cycle put in its outputs
// (mission_node.hpp does it on LCM). The same inputs give the same decisions.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"
#include "palace/core/time.hpp"
#include "palace/mission/heading_optimiser.hpp"
#include "palace/mission/mission_plan.hpp"
#include "palace/mission/site_finder.hpp"
#include "palace/mpe/monocular_estimator.hpp"
#include "palace/track/feature_tracker.hpp"

namespace palace::mission {

enum class Phase {
  kIdle,          // no mission begun
  kTakeoff,       // climbing to the first waypoint's height
  kWaypoints,     // flying the plan
  kPaused,        // hovering on the operator's pause
  kSpiral,        // step 3: the rapid spiral descent from above high_review_m
  kSurveyFly,     // steps 1–4 (and 5's search): to a survey viewpoint
  kSurveySettle,  // hovering there before the picture
  kAnalysing,     // step 5: stereo + SLAD on the picture
  kReview,        // waiting for the operator's approval of the chosen site
  kCentre,        // steps 6–7: on vision, to the viewpoint with the site at the image centre
  kGlide,         // steps 8–10: on vision, glide-slope steps
  kFinal,         // steps 11–12: constant estimate, sonar descent, touchdown
  kLanded,
  kAbortReverse,  // abort after step 7: back up the descent on vision to where GPS was left
  kAbortClimb,    // abort: climbing to the rally height
  kAbortFly,      // … flying to the rally point
  kAborted,       // at the rally point, waiting
};
const char* PhaseName(Phase phase);

enum class Command { kBegin, kPause, kAbort, kApprove, kReject };
const char* CommandName(Command command);

// One request for the vehicle (vehicle_waypoint_t, vehicle_command_t).
struct VehicleRequest {
  enum class Kind { kWaypoint, kHold, kLand } kind = Kind::kWaypoint;
  int waypoint_id = -1;
  Eigen::Vector3d p_inertial_m = Eigen::Vector3d::Zero();  // kLand: north, east of the site
  double yaw_rad = 0;
  double speed_mps = 0;
};

struct PositionEstimateOut {
  TimeUs t_us = 0;  // the image's exposure
  Eigen::Vector3d p_inertial_m = Eigen::Vector3d::Zero();
  double sigma_m = 0.3;
  TimeUs latency_us = 0;
};

struct TrackerOut {
  TimeUs t_us = 0;
  track::TrackResult result;
};

// Step 4's heading optimisation: the inputs it used (the operator's, the wind from the hover's
// tilt where the operator sent none) and its choice (heading_fuzzy_t, PALACE_HEADING_FUZZY).
struct HeadingOut {
  TimeUs t_us = 0;
  HeadingInputs inputs;
  HeadingChoice choice;
};

// What one cycle decided (reused: Cycle clears it).
struct CycleOutputs {
  std::vector<VehicleRequest> requests;
  std::optional<HeadingOut> heading;
  std::optional<PositionEstimateOut> estimate;
  std::optional<bool> vision_navigation;  // set: switch the vehicle's navigation source
  std::string nav_reason;
  std::optional<SiteAnswer> slad;  // a new SLAD answer
  std::optional<TrackerOut> tracker;
  std::vector<std::string> events;  // one line per decision, for the log and the operator
};

// The tracker as the mission runs it: the navigation predicts each frame's motion, and the
// search window narrows to 41 px (±10 px of travel) round the prediction while the feature is
// matched. The campaign's tracker slips were matches 25–40 px from the prediction, whose own
// error is under 8 px (p99, 640×480) on a good track. The feature and its supports are chosen
// off the lot's painted lines (isotropy ≥ 0.3), and a match on an edge keeps the prediction
// along it (edge_eigen_ratio): the campaign's six touchdowns on a hazard were the feature
// sliding along a north–south stall line in the last glide steps (docs/mission.md).
inline track::TrackerOptions MissionTrackerOptions() {
  track::TrackerOptions o;
  o.predicted_search_side_px = 41;
  o.min_isotropy = 0.3;
  o.edge_eigen_ratio = 0.1;
  return o;
}

struct MissionManagerOptions {
  SiteFinderOptions site_finder;
  track::TrackerOptions tracker = MissionTrackerOptions();
  double settle_s = 2.0;  // hover before a survey picture
  // Lock-step runs take the SLAD answer this long after the picture (simulated time), waiting
  // for the worker if it is late, so that a run does not depend on the machine's speed; real
  // time takes it when it is ready.
  bool deterministic = false;
  double analysis_latency_s = 1.0;
  double takeoff_height_m = 0;  // 0: the first waypoint's height
  double approach_speed_mps = 2.0;
  double spiral_speed_mps = 5.0;  // step 3's spiral: forward speed while it descends
  double glide_speed_mps = 1.0;
  // Hover this long on vision at the site's viewpoint before the glide (the thesis's hover of
  // Fig. 3.12, where late attitude made it oscillate; §3.4).
  double vision_hover_s = 0;
  mpe::MonocularEstimatorOptions mpe;  // synchronise = false: §3.4's failure, for comparison
  // On vision, the longest time without a position fix before an abort (the vehicle
  // dead-reckons meanwhile: a camera stall of 2 s is ridden out).
  double max_fix_gap_s = 3.0;
  // MPE's laser gate (mpe::LaserGate; docs/mission.md, "The laser gate"): a fix only from a
  // laser spot near the tracked feature and, on vision, at the expected height; vision
  // navigation begins at the first such fix. false: every estimate, vision at once (the
  // thesis).
  bool laser_gate = true;
  // On vision the gate's tolerance grows this fast with the age of its anchor (the last
  // accepted laser height): the navigation's height drifts slowly between fixes, and a faster
  // growth let a car roof 1.3 m up through after half a second of refusals (campaign trial 48).
  double laser_gate_growth_mps = 0.2;
  // Centring and glide steps: a laser height under this is an abort (the glide's lowest step is
  // 3 m; a car roof under the spot there reads 1.5 m).
  double min_glide_height_m = 1.0;
  // Watchdogs (aborts): the centring on GPS waiting for a gated estimate, and the final descent
  // (3 m at 0.3–1 m/s takes under 15 s).
  double max_centring_s = 60;
  double max_final_descent_s = 60;
  // Over the centring viewpoint on GPS, a laser spot further than MPE's trust radius from the
  // feature (the GPS has wandered since the survey picture) moves the vehicle by the spot's
  // offset, seen in the image, up to this many times before the centring gives up.
  int max_recentres = 3;
  // Step 7 shifts the estimates (and the site) by the navigation's drift on GPS since the
  // survey picture, so the switch to vision puts no step into the navigation (false: the
  // estimates in the picture's frame, as the thesis fed them).
  bool continuous_vision_switch = true;
};

// The inputs, each stamped at its source.
struct StateIn {
  TimeUs t_us = 0;
  EulerAngles attitude;
  Eigen::Vector3d p_inertial_m = Eigen::Vector3d::Zero();  // the vehicle's navigation
  Eigen::Vector3d v_inertial_mps = Eigen::Vector3d::Zero();
};
struct VehicleStatusIn {
  TimeUs t_us = 0;
  bool on_ground = false;
  bool touched_down = false;
  bool touchdown_hazard = false;
  Eigen::Vector3d touchdown_p_inertial_m = Eigen::Vector3d::Zero();
  double touchdown_speed_mps = 0;
};

class MissionManager {
 public:
  static Expected<std::unique_ptr<MissionManager>> Create(const MissionPlan& plan,
                                                          const RigGeometry& rig,
                                                          const MissionManagerOptions& options);

  void OnState(const StateIn& state);
  void OnLaser(TimeUs t_us, std::optional<double> range_m);
  void OnFrame(TimeUs t_us, const cv::Mat& left, const cv::Mat& right);
  void OnAchieved(TimeUs t_us, int waypoint_id);
  void OnVehicleStatus(const VehicleStatusIn& status);
  // Refused (with the reason) in a phase where the command means nothing.
  Status OnCommand(Command command, TimeUs now_us);
  // §3.2.2: before the start, appended; while paused, relayed to the vehicle at once;
  // otherwise discarded (the error says so).
  Status OnWaypoints(const std::vector<MissionWaypoint>& waypoints, bool replace, TimeUs now_us);
  void SetAutonomy(AutonomyLevel level, double approval_timeout_s);
  // Step 4's fuzzy-logic variables (Tables 3.1/3.2, heading_fuzzy_t): used when the LAND
  // waypoint gives no heading. Refused (named) when out of their domains.
  Status SetHeadingInputs(const HeadingInputs& inputs);

  // The 10 Hz cycle at now_us.
  Status Cycle(TimeUs now_us, CycleOutputs* out);

  Phase phase() const { return m_phase; }
  int step() const;  // §3.3's step (1–12) in the landing procedure, 0 outside it
  const std::string& text() const { return m_text; }
  int current_waypoint_id() const { return m_waypoint_id; }
  double height_above_ground_m() const { return m_height_m; }
  bool on_vision() const { return m_on_vision; }
  const MissionPlan& plan() const { return m_plan; }
  // The chosen site (NED), once step 5 found one.
  const std::optional<Eigen::Vector3d>& site_inertial_m() const { return m_site; }
  // The exposure of the picture SLAD chose it in (its position is the navigation's then).
  TimeUs site_exposure_t_us() const { return m_site_exposure_t_us; }
  const std::optional<SiteAnswer>& last_slad() const { return m_last_slad; }
  // Every SLAD answer of the mission (the first 64), with the picture it judged.
  const std::vector<SiteAnswer>& slad_decisions() const { return m_decisions; }
  const std::optional<VehicleStatusIn>& touchdown() const { return m_touchdown; }
  const std::optional<PositionEstimateOut>& last_estimate() const { return m_last_estimate; }
  // Whether the cameras should stream now (camera_control_t): from half a second before a
  // survey picture until SLAD's answer, and while the site is tracked (review, centre, glide,
  // final). The rest of the flight needs no images.
  bool cameras_wanted() const;

 private:
  MissionManager(const MissionPlan& plan, const RigGeometry& rig,
                 const MissionManagerOptions& options)
      : m_plan(plan), m_rig(rig), m_options(options) {}
  void Enter(Phase phase, const std::string& text, CycleOutputs* out);
  void ApplyCommand(Command command, const StateIn& state, CycleOutputs* out);
  Status Advance(TimeUs now_us, CycleOutputs* out);
  Status SubmitSurveyPicture(TimeUs now_us, CycleOutputs* out);
  void SendWaypoint(const Eigen::Vector3d& p, double yaw_rad, double speed_mps, CycleOutputs* out);
  std::optional<StateIn> StateAt(TimeUs t_us) const;
  void BeginLanding(CycleOutputs* out);
  void FlyToSurvey(CycleOutputs* out);
  void NextSearchPoint(CycleOutputs* out);
  void OnAnswer(const SiteAnswer& answer, CycleOutputs* out);
  void FlyToCentre(CycleOutputs* out);
  Status StartTracking(const SiteAnswer& answer, CycleOutputs* out);
  void TrackFrames(TimeUs now_us, CycleOutputs* out);
  track::TrackPrediction PredictFrame(const StateIn& now) const;
  void TrackOne(TimeUs now_us, TimeUs t_us, const cv::Mat& image,
                const std::optional<StateIn>& state, CycleOutputs* out);
  void EstimateQueued(TimeUs now_us, CycleOutputs* out);
  std::string MissingInputs(TimeUs now_us) const;
  void NextGlideStep(CycleOutputs* out);
  // vision_ok: the vision navigation still works (the operator's abort): after step 7 the
  // descent is reversed on vision first (§3.3). Otherwise GPS at once.
  void Abort(const std::string& why, CycleOutputs* out, bool vision_ok = false);
  void AbortOnGps(const std::string& why, CycleOutputs* out);
  Eigen::Vector2d SearchOffset(int index) const;
  double GroundD() const;
  bool FixesInFinalDescent();
  mpe::LaserGate GateFor(TimeUs t_us, const std::optional<StateIn>& state) const;
  bool Recentre(TimeUs now_us, CycleOutputs* out);
  void NextSpiralWaypoint(CycleOutputs* out);
  double ChooseLandingHeading(const StateIn& now, CycleOutputs* out);
  // The decision under review (Phase::kReview) taken: approved (by the operator, or `how` says
  // the timeout took it) or rejected.
  void ResolveReview(bool approved, const std::string& how, CycleOutputs* out);
  void ArriveAtSurvey(CycleOutputs* out);
  bool ReverifyAtGlideStep(TimeUs now_us, CycleOutputs* out);
  bool TakePicture(TimeUs now_us, TimeUs not_before_us, SiteRequest* req);
  bool MoveToNewSite(const SiteAnswer& answer, CycleOutputs* out);
  void SettleForSurvey(CycleOutputs* out);

  MissionPlan m_plan;
  RigGeometry m_rig;
  MissionManagerOptions m_options;
  std::unique_ptr<SiteFinder> m_finder;
  std::optional<track::FeatureTracker> m_tracker;
  std::optional<mpe::MonocularEstimator> m_mpe;
  Eigen::Matrix3d m_K = Eigen::Matrix3d::Identity(), m_K_inverse = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d m_R_body_from_camera = Eigen::Matrix3d::Identity();
  double m_hfov_rad = 1, m_vfov_rad = 1;

  Phase m_phase = Phase::kIdle, m_paused_from = Phase::kIdle;
  std::string m_text = "no mission begun";
  TimeUs m_now_us = 0, m_phase_since_us = 0, m_settle_until_us = 0, m_answer_due_us = 0;
  std::size_t m_next_waypoint = 0;  // index into the plan
  int m_waypoint_id = -1, m_next_id = 1000;
  Eigen::Vector3d m_target = Eigen::Vector3d::Zero();
  double m_target_yaw_rad = 0, m_target_speed_mps = 0;
  std::optional<int> m_achieved;
  bool m_hovering = false;
  TimeUs m_hover_until_us = 0;

  // Inputs.
  std::array<StateIn, 512> m_states{};  // 5 s of 100 Hz state, a ring
  std::size_t m_state_count = 0;
  std::optional<double> m_laser_m;
  double m_height_m = std::numeric_limits<double>::quiet_NaN();
  cv::Mat m_left, m_right;  // the newest pair (m_left: a view of m_track_frames' newest slot)
  TimeUs m_frame_t_us = -1, m_tracked_frame_t_us = -1;
  // The newest frames (left), for tracking each once its state has arrived; a ring of 3.2 s
  // at 10 Hz, longer than SLAD's answer takes: the tracker starts on the survey picture and
  // catches up through every frame since (a gap of frames is a jump in the image, and the
  // first match after it the likeliest slip).
  std::array<cv::Mat, 32> m_track_frames;
  std::array<TimeUs, 32> m_track_frame_t_us{};
  std::size_t m_track_frames_end = 0;
  std::optional<VehicleStatusIn> m_status, m_touchdown;

  // The landing procedure.
  AutonomyLevel m_autonomy = AutonomyLevel::kFull;
  double m_approval_timeout_s = 30;
  double m_landing_yaw_rad = 0, m_survey_height_m = 12;
  HeadingInputs m_heading_inputs;
  // The autonomy levels' key decisions (§3.2): approve_site reviews the chosen site;
  // approve_all also step 1's nominal landing point in view and step 7's switch to vision.
  enum class Review { kNone, kNominalPoint, kSite, kVisionSwitch };
  void StartReview(Review kind, const std::string& what, CycleOutputs* out);
  Review m_review = Review::kNone;
  bool m_nominal_reviewed = false, m_vision_approved = false;
  Eigen::Vector2d m_search_centre = Eigen::Vector2d::Zero(),
                  m_survey_target = Eigen::Vector2d::Zero();
  int m_search_index = 0;
  std::optional<SiteAnswer> m_last_slad, m_pending_site;
  std::vector<SiteAnswer> m_decisions;
  std::optional<Eigen::Vector3d> m_site;
  bool m_final_estimate_held = false;  // step 11: below the constant-estimate height
  TimeUs m_site_exposure_t_us = 0;
  bool m_on_vision = false, m_tracking = false;
  bool m_vision_pending = false;  // site chosen; vision from MPE's first gated estimate
  struct GateAnchor {
    TimeUs t_us = 0;
    double height_m = 0;  // the accepted estimate's laser height
    double nav_d_m = 0;   // the navigation's down at its exposure
  };
  std::optional<GateAnchor> m_gate_anchor;
  std::optional<TimeUs> m_centre_arrived_us;  // over the centring viewpoint, still pending
  std::vector<Eigen::Vector3d> m_spiral;      // step 3's waypoints (allocated when it begins)
  std::size_t m_spiral_index = 0;
  int m_recentres = 0;  // the centring's moves to put the spot on the site
  struct SpotOffset {
    TimeUs t_us = 0;
    Eigen::Vector2d spot_to_feature_ne_m{0, 0};
  };
  std::optional<SpotOffset> m_spot_offset;          // the last refused estimate's, while pending
  std::optional<Eigen::Vector3d> m_vision_start_p;  // the navigation's position at step 7
  // The navigation's position − MPE's at step 7: added to every estimate since (and the site).
  Eigen::Vector3d m_vision_offset_m = Eigen::Vector3d::Zero();
  double m_glide_height_m = 0;
  std::optional<PositionEstimateOut> m_last_estimate;
  std::optional<StateIn> m_previous_frame_state;  // the last tracked frame's exposure
  std::optional<Command> m_pending_command;
  cv::Mat m_picture_left, m_picture_right;  // the survey picture awaiting its state
  TimeUs m_picture_t_us = -1;
  // Steps 8–10: the glide height last re-verified, an analysis under way, and the tracked
  // pixel of its picture (MPE's old point when the site moves).
  double m_verified_height_m = -1;
  bool m_reverifying = false;
  // The tracked pixel of the last frames (exposure, pixel), a ring: MPE's old point in a
  // re-verification picture.
  std::array<std::pair<TimeUs, Eigen::Vector2d>, 32> m_tracked_px{};
  std::size_t m_tracked_px_end = 0;
  std::optional<Eigen::Vector2d> TrackedPixelAt(TimeUs t_us) const;
  TimeUs m_last_fix_us = 0;
  // Tracked images awaiting their attitude and range (exposure, pixel), a ring.
  std::array<std::pair<TimeUs, Eigen::Vector2d>, 16> m_mpe_queue{};
  std::size_t m_mpe_queue_begin = 0, m_mpe_queue_end = 0;
  std::optional<MissionWaypoint> m_relay;  // a manual waypoint while paused
};

}  // namespace palace::mission
