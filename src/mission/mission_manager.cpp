#include "palace/mission/mission_manager.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "palace/mission/spiral_descent.hpp"
#include "palace/mpe/waypoint_geometry.hpp"

namespace palace::mission {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The cameras start streaming this long before a survey picture is due (the auto-exposure has
// a few frames to settle, and a frame of the hover is there when the settle ends).
constexpr TimeUs kCameraLeadUs = 500'000;

std::string Metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f m", v);
  return buf;
}

std::string NorthEastText(const Eigen::Vector2d& ne) {
  return "(" + Metres(ne.x()) + " N, " + Metres(ne.y()) + " E)";
}

// The outward square spiral of step 5(d): cells (along, across) in survey-footprint units,
// (0, 0) first, then ring by ring.
Eigen::Vector2i SpiralCell(int index) {
  if (index == 0) return {0, 0};
  int x = 0, y = 0, dx = 1, dy = 0, run = 1, k = 0;
  while (true) {
    for (int twice = 0; twice < 2; ++twice) {
      for (int i = 0; i < run; ++i) {
        x += dx;
        y += dy;
        if (++k == index) return {x, y};
      }
      const int t = dx;  // turn left
      dx = -dy;
      dy = t;
    }
    ++run;
  }
}

}  // namespace

const char* PhaseName(Phase phase) {
  switch (phase) {
    case Phase::kIdle:
      return "idle";
    case Phase::kTakeoff:
      return "takeoff";
    case Phase::kWaypoints:
      return "waypoints";
    case Phase::kPaused:
      return "paused";
    case Phase::kSpiral:
      return "spiral";
    case Phase::kSurveyFly:
      return "survey_fly";
    case Phase::kSurveySettle:
      return "survey_settle";
    case Phase::kAnalysing:
      return "analysing";
    case Phase::kReview:
      return "review";
    case Phase::kCentre:
      return "centre";
    case Phase::kGlide:
      return "glide";
    case Phase::kFinal:
      return "final";
    case Phase::kLanded:
      return "landed";
    case Phase::kAbortReverse:
      return "abort_reverse";
    case Phase::kAbortClimb:
      return "abort_climb";
    case Phase::kAbortFly:
      return "abort_fly";
    case Phase::kAborted:
      return "aborted";
  }
  return "?";
}

const char* CommandName(Command command) {
  switch (command) {
    case Command::kBegin:
      return "begin";
    case Command::kPause:
      return "pause";
    case Command::kAbort:
      return "abort";
    case Command::kApprove:
      return "approve";
    case Command::kReject:
      return "reject";
  }
  return "?";
}

Expected<std::unique_ptr<MissionManager>> MissionManager::Create(
    const MissionPlan& plan, const RigGeometry& rig, const MissionManagerOptions& options) {
  PALACE_RETURN_IF_ERROR(plan.Validate());
  std::unique_ptr<MissionManager> m(new MissionManager(plan, rig, options));
  auto finder = SiteFinder::Create(rig, options.site_finder);
  if (!finder) return finder.error();
  m->m_finder = std::move(*finder);
  auto tracker = track::FeatureTracker::Create(options.tracker);
  if (!tracker) return tracker.error().WithContext("tracker");
  m->m_tracker.emplace(std::move(*tracker));
  auto geometry = mpe::MpeGeometry::Create(rig.left, rig.T_body_from_rig);
  if (!geometry) return geometry.error().WithContext("MPE geometry");
  auto estimator = mpe::MonocularEstimator::Create(*geometry, options.mpe);
  if (!estimator) return estimator.error().WithContext("MPE");
  m->m_mpe.emplace(std::move(*estimator));
  auto intrinsics = rig.left.ToIntrinsics();
  if (!intrinsics) return intrinsics.error().WithContext("left camera");
  const auto& [k, T_rig_from_camera] = *intrinsics;
  m->m_K << k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1;
  m->m_K_inverse = m->m_K.inverse();
  m->m_R_body_from_camera = rig.T_body_from_rig.R * T_rig_from_camera.R;
  m->m_hfov_rad = 2 * std::atan(0.5 * rig.left.size().width_px / k.fx_px);
  m->m_vfov_rad = 2 * std::atan(0.5 * rig.left.size().height_px / k.fy_px);
  m->m_autonomy = plan.autonomy;
  m->m_approval_timeout_s = plan.approval_timeout_s;
  m->m_left.create(rig.left.size().height_px, rig.left.size().width_px, CV_8UC1);
  m->m_right.create(rig.left.size().height_px, rig.left.size().width_px, CV_8UC1);
  for (cv::Mat& f : m->m_track_frames)
    f.create(rig.left.size().height_px, rig.left.size().width_px, CV_8UC1);
  return m;
}

int MissionManager::step() const {
  switch (m_phase) {
    case Phase::kSpiral:
      return 3;
    case Phase::kSurveyFly:
    case Phase::kSurveySettle:
      return m_search_index == 0 ? 2 : 5;
    case Phase::kAnalysing:
      return 5;
    case Phase::kReview:
      return m_review == Review::kNominalPoint ? 1 : m_review == Review::kVisionSwitch ? 7 : 5;
    case Phase::kCentre:
      return 7;
    case Phase::kGlide:
      return 8 + std::clamp(static_cast<int>((m_survey_height_m - m_glide_height_m) /
                                             m_plan.landing.glide_step_m) -
                                1,
                            0, 2);
    case Phase::kFinal:
      return m_height_m < 1.0 ? 12 : 11;
    default:
      return 0;
  }
}

// ---- Inputs -------------------------------------------------------------------------------

void MissionManager::OnState(const StateIn& state) {
  m_states[m_state_count % m_states.size()] = state;
  ++m_state_count;
  (void)m_mpe->AddAttitude(state.t_us, state.attitude);
}

void MissionManager::OnLaser(TimeUs t_us, std::optional<double> range_m) {
  m_laser_m = range_m;
  if (!range_m) return;
  (void)m_mpe->AddRange(t_us, *range_m);
  if (m_state_count == 0) return;
  const StateIn& s = m_states[(m_state_count - 1) % m_states.size()];
  // Eq. 3.1 (the exact form for any roll and pitch: eq. 2.13).
  const auto h =
      mpe::HeightAboveLaserSpot(m_mpe->geometry(), m_mpe->options().limits, *range_m, s.attitude);
  if (h.status == mpe::MpeStatus::kOk) m_height_m = h.height_m;
}

void MissionManager::OnFrame(TimeUs t_us, const cv::Mat& left, const cv::Mat& right) {
  if (left.size() != m_left.size() || right.size() != m_right.size() || left.type() != CV_8UC1 ||
      right.type() != CV_8UC1)
    return;  // counted by the node; not the rig's pair
  // One copy of the left image: into the tracking ring, whose newest slot m_left then shares.
  const std::size_t slot = m_track_frames_end++ % m_track_frames.size();
  left.copyTo(m_track_frames[slot]);
  m_track_frame_t_us[slot] = t_us;
  m_left = m_track_frames[slot];
  right.copyTo(m_right);
  m_frame_t_us = t_us;
}

void MissionManager::OnAchieved(TimeUs, int waypoint_id) {
  if (waypoint_id == m_waypoint_id) m_achieved = waypoint_id;
}

void MissionManager::OnVehicleStatus(const VehicleStatusIn& status) {
  m_status = status;
}

void MissionManager::SetAutonomy(AutonomyLevel level, double approval_timeout_s) {
  m_autonomy = level;
  m_approval_timeout_s = approval_timeout_s;
}

Status MissionManager::SetHeadingInputs(const HeadingInputs& inputs) {
  PALACE_RETURN_IF_ERROR(ValidateHeadingInputs(inputs));
  m_heading_inputs = inputs;
  return Status::Ok();
}

// Step 4 (heading_optimiser.hpp) from the operator's variables; a wind direction nobody sent is
// read from the hover's tilt (the mean attitude of the last 3 s of states slower than 0.5 m/s:
// a decelerating vehicle leans against its motion, not the wind). The heading flown in on is
// the preferred one.
double MissionManager::ChooseLandingHeading(const StateIn& now, CycleOutputs* out) {
  HeadingInputs in = m_heading_inputs;
  if (!std::isfinite(in.wind_from_rad)) {
    EulerAngles mean;
    int n = 0;
    const std::size_t count = std::min(m_state_count, m_states.size());
    for (std::size_t i = 0; i < count; ++i) {
      const StateIn& s = m_states[(m_state_count - 1 - i) % m_states.size()];
      if (now.t_us - s.t_us > 3'000'000) break;
      if (s.v_inertial_mps.head<2>().norm() > 0.5) continue;
      mean.roll_rad += s.attitude.roll_rad;
      mean.pitch_rad += s.attitude.pitch_rad;
      ++n;
    }
    if (n > 0) {
      mean.roll_rad /= n;
      mean.pitch_rad /= n;
      mean.yaw_rad = now.attitude.yaw_rad;
      if (const auto wind = WindFromHoverTilt(mean)) {
        in.wind_from_rad = wind->from_rad;
        in.windy = WindyFromTilt(wind->tilt_rad);
      }
    }
  }
  HeadingView view;
  view.camera_pitch_rad = m_rig.camera_pitch_rad;
  view.half_fov_rad = std::atan(std::hypot(std::tan(0.5 * m_hfov_rad), std::tan(0.5 * m_vfov_rad)));
  view.height_m = m_plan.landing.survey_height_m;
  const auto choice = OptimiseHeading(in, view, now.attitude.yaw_rad);
  if (!choice) {  // (inputs validated when set; the view is the rig's)
    out->events.push_back("step 4: heading optimisation failed (" + choice.error().message +
                          "); keeping the heading flown in on");
    return now.attitude.yaw_rad;
  }
  out->heading = HeadingOut{m_now_us, in, *choice};
  char text[160];
  std::snprintf(text, sizeof text,
                "step 4: landing heading %.0f deg (into the wind %.2f, shadow out %.2f, wind's "
                "weight %.2f)",
                RadToDeg(choice->heading_rad), choice->into_wind, choice->shadow_out,
                choice->wind_importance);
  out->events.push_back(text);
  return choice->heading_rad;
}

std::optional<StateIn> MissionManager::StateAt(TimeUs t_us) const {
  if (m_state_count == 0) return std::nullopt;
  const std::size_t n = std::min(m_state_count, m_states.size());
  std::optional<StateIn> best;
  for (std::size_t i = 0; i < n; ++i) {
    const StateIn& s = m_states[(m_state_count - 1 - i) % m_states.size()];
    if (!best || std::llabs(s.t_us - t_us) < std::llabs(best->t_us - t_us)) best = s;
    if (s.t_us < t_us) break;
  }
  if (best && std::llabs(best->t_us - t_us) > 50'000) return std::nullopt;
  return best;
}

// In the final descent: the navigation's height above the site is still over the
// constant-estimate height (once under it, no more fixes until touchdown).
bool MissionManager::FixesInFinalDescent() {
  // At the thesis's settings (the constant estimate from the last glide step's height) none:
  // fixes in the final descent are only for a lower constant-estimate height set on purpose
  // (an estimate gone wrong there fed the navigation a climb: the campaign's trial 84 hovered
  // in its final descent until the time-out).
  if (m_plan.landing.constant_estimate_below_m >= m_plan.landing.final_glide_height_m) return false;
  if (!m_site || m_state_count == 0 || m_final_estimate_held) return false;
  const StateIn& s = m_states[(m_state_count - 1) % m_states.size()];
  if (m_site->z() - s.p_inertial_m.z() > m_plan.landing.constant_estimate_below_m) return true;
  m_final_estimate_held = true;
  return false;
}

double MissionManager::GroundD() const {
  // The ground under the laser spot, from the newest state and the laser height; D = 0 (the
  // mission file's datum) until both are known.
  if (m_state_count == 0 || !std::isfinite(m_height_m)) return 0.0;
  return m_states[(m_state_count - 1) % m_states.size()].p_inertial_m.z() + m_height_m;
}

Status MissionManager::OnCommand(Command command, TimeUs now_us) {
  m_now_us = now_us;
  const auto refuse = [&](const std::string& why) {
    return MakeError(
        ErrorCode::kFailedPrecondition,
        std::string(CommandName(command)) + " refused in phase " + PhaseName(m_phase) + ": " + why);
  };
  switch (command) {
    case Command::kBegin:
      if (m_phase == Phase::kIdle) {
        m_pending_command = Command::kBegin;
        return Status::Ok();
      }
      if (m_phase == Phase::kPaused) {
        m_pending_command = Command::kBegin;
        return Status::Ok();
      }
      return refuse("the mission is already under way");
    case Command::kPause:
      if (m_phase == Phase::kIdle || m_phase == Phase::kPaused || m_phase == Phase::kLanded ||
          m_phase == Phase::kAborted)
        return refuse("nothing to pause");
      if (m_on_vision) return refuse("on vision navigation the descent cannot hover; abort");
      m_pending_command = Command::kPause;
      return Status::Ok();
    case Command::kAbort:
      if (m_phase == Phase::kIdle || m_phase == Phase::kLanded || m_phase == Phase::kAborted ||
          m_phase == Phase::kAbortReverse || m_phase == Phase::kAbortClimb ||
          m_phase == Phase::kAbortFly)
        return refuse("nothing to abort");
      m_pending_command = Command::kAbort;
      return Status::Ok();
    case Command::kApprove:
    case Command::kReject:
      if (m_phase != Phase::kReview) return refuse("nothing is under review");
      m_pending_command = command;
      return Status::Ok();
  }
  return refuse("unknown command");
}

Status MissionManager::OnWaypoints(const std::vector<MissionWaypoint>& waypoints, bool replace,
                                   TimeUs now_us) {
  m_now_us = now_us;
  if (m_phase == Phase::kIdle) {
    std::vector<MissionWaypoint> next = replace ? waypoints : m_plan.waypoints;
    if (!replace) {
      // Appended before the landing waypoint, which stays the last.
      const MissionWaypoint land = next.back();
      next.pop_back();
      next.insert(next.end(), waypoints.begin(), waypoints.end());
      for (MissionWaypoint& w : next)
        w.land = false;
      next.push_back(land);
    }
    MissionPlan plan = m_plan;
    plan.waypoints = next;
    for (std::size_t i = 0; i < plan.waypoints.size(); ++i)
      plan.waypoints[i].id = static_cast<int>(i) + 1;
    PALACE_RETURN_IF_ERROR(plan.Validate());
    m_plan = plan;
    return Status::Ok();
  }
  if (m_phase == Phase::kPaused) {
    if (waypoints.empty()) return MakeError(ErrorCode::kInvalidArgument, "no waypoint to relay");
    m_relay = waypoints.front();
    return Status::Ok();
  }
  return MakeError(ErrorCode::kFailedPrecondition,
                   std::string("waypoints discarded: the mission is under way (phase ") +
                       PhaseName(m_phase) + "); pause it first");
}

// What the vision estimate lacks now, for an abort's reason.
std::string MissionManager::MissingInputs(TimeUs now_us) const {
  std::string why;
  auto add = [&why](const char* what) { why += why.empty() ? what : std::string(", ") + what; };
  if (now_us - m_frame_t_us > 1'000'000) add("no camera frame");
  if (!m_laser_m) add("no laser range");
  if (m_state_count == 0 ||
      now_us - m_states[(m_state_count - 1) % m_states.size()].t_us > 1'000'000)
    add("no attitude");
  if (why.empty()) add("estimates refused");
  return why;
}

// ---- Decisions ------------------------------------------------------------------------------

void MissionManager::Enter(Phase phase, const std::string& text, CycleOutputs* out) {
  m_phase = phase;
  m_phase_since_us = m_now_us;
  m_text = text;
  out->events.push_back(std::string(PhaseName(phase)) + ": " + text);
}

void MissionManager::SendWaypoint(const Eigen::Vector3d& p, double yaw_rad, double speed_mps,
                                  CycleOutputs* out) {
  VehicleRequest r;
  r.kind = VehicleRequest::Kind::kWaypoint;
  r.waypoint_id = m_waypoint_id = m_next_id++;
  r.p_inertial_m = m_target = p;
  r.yaw_rad = m_target_yaw_rad = yaw_rad;
  r.speed_mps = m_target_speed_mps = speed_mps;
  m_achieved.reset();
  out->requests.push_back(r);
}

void MissionManager::BeginLanding(CycleOutputs* out) {
  const MissionWaypoint& land = m_plan.waypoints.back();
  const StateIn& s = m_states[(m_state_count - 1) % m_states.size()];
  // Step 4's heading: the LAND waypoint's, else the fuzzy optimisation's.
  m_landing_yaw_rad = std::isfinite(land.yaw_rad) ? land.yaw_rad : ChooseLandingHeading(s, out);
  m_survey_height_m = m_plan.landing.survey_height_m;
  m_nominal_reviewed = m_vision_approved = false;
  m_search_centre = m_plan.nominal_landing_ne_m();
  m_survey_target = m_search_centre;
  m_search_index = 0;
  out->events.push_back("landing procedure begun at the nominal point " +
                        NorthEastText(m_search_centre));
  // Steps 2–3: above high_review_m (the 61 m rule) a rapid spiral descent to descend_to_m
  // round the nominal point first; lower, straight to the survey viewpoint. The height is eq.
  // 3.1's from the laser, else the navigation's above the mission's datum.
  const LandingSettings& l = m_plan.landing;
  const double height_m = std::isfinite(m_height_m) ? m_height_m : GroundD() - s.p_inertial_m.z();
  m_spiral.clear();
  m_spiral_index = 0;
  if (height_m > l.high_review_m) {
    SpiralDescent spiral;
    spiral.centre_ne_m = m_search_centre;
    spiral.ground_d_m = s.p_inertial_m.z() + height_m;
    spiral.from_height_m = height_m;
    spiral.to_height_m = l.descend_to_m;
    spiral.radius_m = l.spiral_radius_m;
    spiral.drop_per_turn_m = l.spiral_drop_per_turn_m;
    const Eigen::Vector2d from = s.p_inertial_m.head<2>() - m_search_centre;
    spiral.start_bearing_rad = from.norm() > 1e-3 ? std::atan2(from.y(), from.x()) : 0.0;
    if (auto w = SpiralDescentWaypoints(spiral); w) m_spiral = std::move(*w);
  }
  if (m_spiral.empty()) {
    FlyToSurvey(out);
    return;
  }
  SendWaypoint(m_spiral.front(), kNaN, m_options.spiral_speed_mps, out);
  Enter(Phase::kSpiral,
        "rapid spiral descent from " + Metres(height_m) + " to " + Metres(l.descend_to_m) +
            " round the nominal point (" + std::to_string(m_spiral.size()) + " waypoints)",
        out);
}

// Step 3: the spiral's next waypoint, or at its end the survey viewpoint.
void MissionManager::NextSpiralWaypoint(CycleOutputs* out) {
  if (++m_spiral_index < m_spiral.size()) {
    SendWaypoint(m_spiral[m_spiral_index], kNaN, m_options.spiral_speed_mps, out);
    return;
  }
  FlyToSurvey(out);
}

void MissionManager::FlyToSurvey(CycleOutputs* out) {
  // Eqs. 3.2–3.3: the viewpoint that has the target at the image centre from the survey height.
  const Eigen::Vector2d vp = mpe::ViewpointNorthEast(m_survey_target, m_survey_height_m,
                                                     m_landing_yaw_rad, m_rig.camera_pitch_rad);
  SendWaypoint(Eigen::Vector3d(vp.x(), vp.y(), GroundD() - m_survey_height_m), m_landing_yaw_rad,
               m_options.approach_speed_mps, out);
  Enter(Phase::kSurveyFly,
        "to the survey viewpoint " + NorthEastText(vp) + " at " + Metres(m_survey_height_m) +
            " for " + NorthEastText(m_survey_target),
        out);
}

Eigen::Vector2d MissionManager::SearchOffset(int index) const {
  // Eqs. 3.4–3.5: the ground one picture covers at the survey height, less the overlap.
  const mpe::GroundFootprint f = mpe::ViewFootprint(m_plan.landing.survey_height_m,
                                                    m_rig.camera_pitch_rad, m_hfov_rad, m_vfov_rad);
  // The overlap is also at least the lander's base and a metre: a safe disk that one picture
  // cuts at its edge is then whole in the next (the thesis's 10 % of a 12 m footprint, 1.2 m,
  // can cut a clearing of the lander's size in both pictures, and the search passes it by).
  const double min_overlap_m = m_options.site_finder.lander_base_m + 1.0;
  const auto step = [&](double extent_m) {
    return std::max(1.0, extent_m - std::max(extent_m * m_plan.landing.overlap, min_overlap_m));
  };
  const double along = std::isfinite(f.length_m) ? f.length_m : f.near_width_m;
  const double step_along = step(along);
  const double step_across = step(f.near_width_m);
  const Eigen::Vector2i cell = SpiralCell(index);
  const Eigen::Vector2d forward(std::cos(m_landing_yaw_rad), std::sin(m_landing_yaw_rad));
  const Eigen::Vector2d right(-forward.y(), forward.x());
  return cell.x() * step_along * forward + cell.y() * step_across * right;
}

void MissionManager::NextSearchPoint(CycleOutputs* out) {
  // A "descend" lowers the survey for its own spot only: the search goes on from the survey
  // height, whose footprint sets the spiral's steps.
  m_survey_height_m = m_plan.landing.survey_height_m;
  ++m_search_index;
  const Eigen::Vector2d offset = SearchOffset(m_search_index);
  if (offset.norm() > m_plan.landing.search_radius_m) {
    Abort("no safe site within " + Metres(m_plan.landing.search_radius_m) + " of the nominal point",
          out);
    return;
  }
  m_survey_target = m_search_centre + offset;
  FlyToSurvey(out);
}

void MissionManager::OnAnswer(const SiteAnswer& answer, CycleOutputs* out) {
  m_last_slad = answer;
  if (m_decisions.size() < 64) m_decisions.push_back(answer);
  out->slad = answer;
  if (!answer.ok) {
    out->events.push_back("site analysis failed: " + answer.error + "; searching on");
    NextSearchPoint(out);
    return;
  }
  if (answer.site.found) {
    // Step 6 on SLAD's own picture: the tracker starts at the site's pixel in it and MPE places
    // its landing point from the navigation position of that exposure, the one the site was
    // placed from, so the site and MPE share one frame.
    if (Status st = StartTracking(answer, out); !st) {
      out->events.push_back("site " + NorthEastText(answer.site_inertial_m.head<2>()) +
                            " cannot be tracked (" + st.error().message + "); searching on");
      NextSearchPoint(out);
      return;
    }
    m_pending_site = answer;
    if (m_autonomy != AutonomyLevel::kFull) {
      StartReview(Review::kSite, "site " + NorthEastText(answer.site_inertial_m.head<2>()), out);
      return;
    }
    m_site = answer.site_inertial_m;
    m_site_exposure_t_us = answer.exposure_t_us;
    FlyToCentre(out);
    return;
  }
  if (answer.descend) {
    const double lower = m_survey_height_m - m_plan.landing.glide_step_m;
    if (lower < m_plan.landing.min_survey_height_m) {
      out->events.push_back("SLAD: " + answer.site.reason + "; already at the lowest survey");
      NextSearchPoint(out);
      return;
    }
    m_survey_height_m = lower;
    // The closer look is aimed at the roomiest spot of the picture (the lower view covers less
    // ground: aimed at the old target it can miss the clearing that the picture hinted at).
    if (answer.look_inertial_m) m_survey_target = answer.look_inertial_m->head<2>();
    out->events.push_back("SLAD: too high to judge; descending to " + Metres(lower) + " over " +
                          NorthEastText(m_survey_target));
    FlyToSurvey(out);
    return;
  }
  out->events.push_back("SLAD: " + answer.site.reason);
  NextSearchPoint(out);
}

void MissionManager::FlyToCentre(CycleOutputs* out) {
  // Step 7: vision navigation from the first estimate whose laser is on the landing point's
  // plane (MPE's laser gate). Until then the centring flies on GPS: with the site off the image
  // centre the laser spot, on the optical axis, lies elsewhere (on a car, in a dip), and a fix
  // from it would put the vehicle off by the height error times the ray's slope.
  m_vision_pending = true;
  m_centre_arrived_us.reset();
  m_recentres = 0;
  m_spot_offset.reset();
  m_vision_offset_m = Eigen::Vector3d::Zero();
  m_vision_start_p.reset();
  m_glide_height_m = m_survey_height_m;
  m_verified_height_m = -1;
  m_reverifying = false;
  const Eigen::Vector2d vp = mpe::ViewpointNorthEast(m_site->head<2>(), m_survey_height_m,
                                                     m_landing_yaw_rad, m_rig.camera_pitch_rad);
  SendWaypoint(Eigen::Vector3d(vp.x(), vp.y(), m_site->z() - m_survey_height_m), m_landing_yaw_rad,
               m_options.approach_speed_mps, out);
  Enter(Phase::kCentre,
        "site " + NorthEastText(m_site->head<2>()) +
            " chosen; centring on it (on vision from MPE's first gated fix)",
        out);
}

Status MissionManager::StartTracking(const SiteAnswer& answer, CycleOutputs* out) {
  const auto state = StateAt(answer.exposure_t_us);
  if (!state) return MakeError(ErrorCode::kNotFound, "no state at the picture's exposure");
  PALACE_RETURN_IF_ERROR(m_tracker->Initialize(answer.left, answer.site_left_px));
  // The landing point on the site's ground plane from stereo (SLAD's site depth, in the same
  // navigation frame), not on the laser's: at the survey picture the laser spot is at the
  // image centre, the site anywhere in the image, and a car roof under the spot would place
  // the landing point off by its height times the ray's slope, for the whole descent.
  const mpe::MpeEstimate e = m_mpe->InitialiseLandingPointOnGround(
      answer.exposure_t_us, m_tracker->initial_px(), state->p_inertial_m,
      answer.site_inertial_m.z(), m_now_us);
  if (!e.valid)
    return MakeError(ErrorCode::kNumericalFailure,
                     std::string("MPE could not place the landing point: ") + ToString(e.status));
  m_tracking = true;
  m_tracked_frame_t_us = answer.exposure_t_us;
  m_previous_frame_state = *state;
  const Eigen::Vector2d q = m_tracker->initial_px();
  out->events.push_back("tracker on the site's feature at pixel (" + std::to_string(q.x()) + ", " +
                        std::to_string(q.y()) + ")");
  return Status::Ok();
}

// §3.4 for the tracker too: each frame is tracked once the state of its exposure has arrived
// (the images may come before the attitude), oldest first, so that its prediction is the
// motion between the two exposures; a frame whose state is over half a second late is tracked
// without one. With the time sync off (options.mpe.synchronise = false: the thesis's
// pipeline, for §3.4's comparison) frames are tracked on arrival.
void MissionManager::TrackFrames(TimeUs now_us, CycleOutputs* out) {
  const std::size_t n = m_track_frames.size();
  std::size_t k = m_track_frames_end > n ? m_track_frames_end - n : 0;
  for (; k < m_track_frames_end && m_tracking; ++k) {
    const TimeUs t_us = m_track_frame_t_us[k % n];
    if (t_us <= m_tracked_frame_t_us) continue;
    const auto state = StateAt(t_us);
    // (Without time sync, the thesis's pipeline, a frame is tracked as it comes.)
    if (!state && m_options.mpe.synchronise && now_us - t_us < 500'000) return;
    TrackOne(now_us, t_us, m_track_frames[k % n], state, out);
  }
}

track::TrackPrediction MissionManager::PredictFrame(const StateIn& now) const {
  // The ground plane's homography between the two exposures, from the navigation's poses:
  // x_cur ~ K R_cur (I + (c_prev − c_cur) nᵀ / h_prev) R_prevᵀ K⁻¹ x_prev, with n the down
  // axis and h_prev the previous camera's height above the site's plane. The motion between
  // frames (centring on the site moves it across the image) is predicted, not only the
  // rotation, so the search window stays on the feature, not on a painted line next to it.
  track::TrackPrediction prediction;
  const StateIn& prev = *m_previous_frame_state;
  const Eigen::Matrix3d R_ib_now = RInertialFromBody(now.attitude);
  const Eigen::Matrix3d R_ib_prev = RInertialFromBody(prev.attitude);
  const Eigen::Matrix3d R_cam_from_inertial_now = (R_ib_now * m_R_body_from_camera).transpose();
  const Eigen::Matrix3d R_inertial_from_cam_prev = R_ib_prev * m_R_body_from_camera;
  const Eigen::Vector3d c_body = m_rig.T_body_from_rig * m_rig.left.C();
  // The camera's motion from the navigation's velocity, not its positions: those step at every
  // fix (a GPS or vision correction), which is no motion of the camera.
  const Eigen::Vector3d c_prev = prev.p_inertial_m + R_ib_prev * c_body;
  const Eigen::Vector3d c_now =
      c_prev +
      0.5 * (now.v_inertial_mps + prev.v_inertial_mps) * UsToSeconds(now.t_us - prev.t_us) +
      (R_ib_now - R_ib_prev) * c_body;
  const double plane_d = m_site           ? m_site->z()
                         : m_pending_site ? m_pending_site->site_inertial_m.z()
                                          : GroundD();
  const double h_prev = plane_d - c_prev.z();
  prediction.K = m_K;
  if (h_prev > 0.5) {
    const Eigen::Matrix3d plane =
        Eigen::Matrix3d::Identity() + (c_prev - c_now) * Eigen::RowVector3d(0, 0, 1) / h_prev;
    prediction.H_cur_from_prev =
        m_K * R_cam_from_inertial_now * plane * R_inertial_from_cam_prev * m_K_inverse;
  } else {
    prediction.R_cur_from_prev = R_cam_from_inertial_now * R_inertial_from_cam_prev;
  }
  return prediction;
}

void MissionManager::TrackOne(TimeUs now_us, TimeUs t_us, const cv::Mat& image,
                              const std::optional<StateIn>& state, CycleOutputs* out) {
  track::TrackPrediction prediction;
  if (state && m_previous_frame_state) prediction = PredictFrame(*state);
  auto result = m_tracker->Update(image, &prediction);
  m_tracked_frame_t_us = t_us;
  m_previous_frame_state = state;
  if (!result) {
    Abort("tracker: " + result.error().message, out);
    return;
  }
  out->tracker = TrackerOut{t_us, *result};
  m_tracked_px[m_tracked_px_end++ % m_tracked_px.size()] = {t_us, result->pixel};
  if (result->state == track::TrackState::kLost) {
    Abort("the tracker lost the landing site", out);
    return;
  }
  // Tracking under review: no fixes until the site is chosen (then, the first switches).
  if (!m_on_vision && !m_vision_pending) return;
  // Coasting on the prediction alone (out of view, or no match and no support consensus) is no
  // observation: no fix from it (the vehicle dead-reckons; max_fix_gap_s bounds the gap).
  if (result->state == track::TrackState::kCoasting && result->support_used == 0) return;
  m_mpe_queue[m_mpe_queue_end++ % m_mpe_queue.size()] = {t_us, result->pixel};
  if (m_mpe_queue_end - m_mpe_queue_begin > m_mpe_queue.size())
    m_mpe_queue_begin = m_mpe_queue_end - m_mpe_queue.size();
  EstimateQueued(now_us, out);
}

// The laser gate (docs/mission.md, "The laser gate"). Before vision (the centring, on GPS): the
// spot near the feature, on the site's flat ground. On vision: the laser's height near the one
// expected from the last accepted laser height and the navigation's change of height since
// (short-term: the navigation's own height is no reference, on GPS its error wanders by a metre
// in seconds and the switch to vision kicks it), with a tolerance growing 0.5 m/s with the
// anchor's age. Refused for max_fix_gap_s, the mission aborts: taking the laser again after a
// long gap made one estimate that had gone wrong kick the navigation's velocity by metres per
// second (the campaign's trial 28 dived into the ground).
mpe::LaserGate MissionManager::GateFor(TimeUs t_us, const std::optional<StateIn>& state) const {
  mpe::LaserGate gate;
  if (!m_options.laser_gate) return gate;
  if (!m_on_vision) {
    gate.spot_near_feature = true;
    return gate;
  }
  if (!state || !m_gate_anchor) return gate;
  const double age_s = UsToSeconds(t_us - m_gate_anchor->t_us);
  gate.expected_height_m =
      m_gate_anchor->height_m - (state->p_inertial_m.z() - m_gate_anchor->nav_d_m);
  gate.extra_tolerance_m = m_options.laser_gate_growth_mps * age_s;
  return gate;
}

// §3.4: each tracked image's estimate waits for the attitude and range of its exposure (up to
// a second); the newest estimate made in this cycle is published.
void MissionManager::EstimateQueued(TimeUs now_us, CycleOutputs* out) {
  while (m_mpe_queue_begin < m_mpe_queue_end) {
    const auto& [t_us, pixel] = m_mpe_queue[m_mpe_queue_begin % m_mpe_queue.size()];
    const std::optional<StateIn> state = StateAt(t_us);
    const mpe::MpeEstimate e = m_mpe->Estimate(t_us, pixel, now_us, GateFor(t_us, state));
    if (e.retry_later() && now_us - t_us < 1'000'000) return;  // its samples are on their way
    ++m_mpe_queue_begin;
    if (m_vision_pending && e.status == mpe::MpeStatus::kLaserOffLandingPlane &&
        e.spot_to_feature_ne_m.allFinite())
      m_spot_offset = SpotOffset{t_us, e.spot_to_feature_ne_m};
    if (!e.valid) continue;  // no estimate for this image (the vehicle dead-reckons)
    if (state)               // the gate's anchor: the laser's accepted height
      m_gate_anchor = GateAnchor{t_us, e.height_m, state->p_inertial_m.z()};
    if (m_vision_pending && m_autonomy == AutonomyLevel::kApproveAll && !m_vision_approved) {
      // Step 7 is the operator's at approve_all: over the viewpoint the first gated estimate
      // asks, the vehicle holds on GPS meanwhile, the estimates are not used.
      if (m_phase == Phase::kCentre && m_achieved)
        StartReview(Review::kVisionSwitch,
                    "the switch to vision navigation (the laser is on the site's plane)", out);
      continue;
    }
    if (m_vision_pending) {
      // Step 7 without a jump: the estimates are in the frame of the GPS at the survey
      // picture (the site's); the navigation has followed the GPS since, which wanders by a
      // metre or two in a minute. Fed as they are, the first fixes would jump the navigation
      // by that (and kick its velocity); shifted onto the navigation's position at the
      // exposure, with the site, the vehicle flies on without a step.
      m_vision_offset_m = Eigen::Vector3d::Zero();
      if (m_options.continuous_vision_switch && state)
        m_vision_offset_m = state->p_inertial_m - e.p_inertial_m;
      *m_site += m_vision_offset_m;
      if (state) m_vision_start_p = state->p_inertial_m;
      m_vision_pending = false;
      m_on_vision = true;
      out->vision_navigation = true;
      out->nav_reason = "laser on the site's plane: vision navigation (step 7)";
      out->events.push_back("vision navigation: the laser is on the site's plane (step 7)");
    }
    PositionEstimateOut p;
    p.t_us = e.t_us;
    p.p_inertial_m = e.p_inertial_m + m_vision_offset_m;
    p.latency_us = e.latency_us;
    out->estimate = p;
    m_last_estimate = p;
    m_last_fix_us = now_us;
  }
}

void MissionManager::NextGlideStep(CycleOutputs* out) {
  const double floor_m = m_plan.landing.final_glide_height_m;
  if (m_glide_height_m <= floor_m + 1e-6) {
    // Steps 11–12: LAND over the site and hold the estimate (the thesis's 3 m, where its
    // feature was too near to track; fixes go on below only down to a constant-estimate height
    // set lower on purpose), then the vehicle lands on sonar.
    VehicleRequest r;
    r.kind = VehicleRequest::Kind::kLand;
    r.p_inertial_m = *m_site;
    r.yaw_rad = m_landing_yaw_rad;
    out->requests.push_back(r);
    Enter(Phase::kFinal,
          "constant estimate; final descent and touchdown at " +
              NorthEastText(r.p_inertial_m.head<2>()),
          out);
    return;
  }
  m_glide_height_m = std::max(floor_m, m_glide_height_m - m_plan.landing.glide_step_m);
  // The glide aims at the chosen site, not at MPE's landing point: that is the tracked feature,
  // which the tracker may have moved up to 15 px to the best texture. Both are in the frame of
  // the GPS position at the tracker's start, which the vision navigation goes on in.
  const Eigen::Vector3d site = *m_site;
  const Eigen::Vector2d vp = mpe::ViewpointNorthEast(site.head<2>(), m_glide_height_m,
                                                     m_landing_yaw_rad, m_rig.camera_pitch_rad);
  SendWaypoint(Eigen::Vector3d(vp.x(), vp.y(), site.z() - m_glide_height_m), m_landing_yaw_rad,
               m_options.glide_speed_mps, out);
  Enter(Phase::kGlide, "glide-slope step to " + Metres(m_glide_height_m), out);
}

// Over the centring viewpoint the site should be under the laser; the GPS has wandered since
// the survey picture (a metre or two in the minute), so it may not be. One settled second after
// arriving, a spot that the image shows further than MPE's trust radius from the feature moves
// the vehicle by that offset (seen relative to the vehicle: no GPS in it), and the wait for a
// gated estimate starts again. True: a move was sent.
bool MissionManager::Recentre(TimeUs now_us, CycleOutputs* out) {
  if (m_recentres >= m_options.max_recentres || !m_spot_offset ||
      now_us - *m_centre_arrived_us < 1'000'000 || now_us - m_spot_offset->t_us > 500'000)
    return false;
  const Eigen::Vector2d offset = m_spot_offset->spot_to_feature_ne_m;
  if (offset.norm() <= m_options.mpe.laser_trust_radius_m) return false;
  const StateIn& s = m_states[(m_state_count - 1) % m_states.size()];
  const Eigen::Vector2d to = s.p_inertial_m.head<2>() + offset;
  SendWaypoint(Eigen::Vector3d(to.x(), to.y(), m_site->z() - m_survey_height_m), m_landing_yaw_rad,
               m_options.approach_speed_mps, out);
  ++m_recentres;
  m_centre_arrived_us.reset();
  m_spot_offset.reset();
  out->events.push_back("centre: the laser spot is " + Metres(offset.norm()) +
                        " from the site's feature; moving " + NorthEastText(offset) +
                        " to put it there (" + std::to_string(m_recentres) + " of " +
                        std::to_string(m_options.max_recentres) + ")");
  return true;
}

void MissionManager::Abort(const std::string& why, CycleOutputs* out, bool vision_ok) {
  out->events.push_back("abort: " + why);
  if (vision_ok && m_on_vision && m_tracking && m_vision_start_p && m_phase != Phase::kFinal) {
    // §3.3: after step 7 the descent is reversed on vision, the tracker still on the site, to
    // where GPS was abandoned (its error there is what the vision frame was built on), then
    // GPS to the rally point. The fix-gap and lost-feature watchdogs still hold: either puts
    // it on GPS at once.
    SendWaypoint(*m_vision_start_p, m_landing_yaw_rad, m_options.glide_speed_mps, out);
    Enter(Phase::kAbortReverse,
          "abort (" + why + "): reversing the descent on vision to " +
              NorthEastText(m_vision_start_p->head<2>()) + " at " +
              Metres(m_site->z() - m_vision_start_p->z()) + ", where GPS was left",
          out);
    return;
  }
  AbortOnGps(why, out);
}

void MissionManager::AbortOnGps(const std::string& why, CycleOutputs* out) {
  m_tracking = false;
  m_vision_pending = false;
  if (m_on_vision) {
    // Back to GPS (at once, or at the end of the reversal on vision).
    m_on_vision = false;
    out->vision_navigation = false;
    out->nav_reason = "abort: " + why;
  }
  const StateIn& s = m_states[(m_state_count - 1) % m_states.size()];
  const double climb_d = std::min(s.p_inertial_m.z(), m_plan.rally_p_inertial_m.z());
  SendWaypoint(Eigen::Vector3d(s.p_inertial_m.x(), s.p_inertial_m.y(), climb_d), kNaN,
               m_options.approach_speed_mps, out);
  Enter(Phase::kAbortClimb, "abort (" + why + "): climbing", out);
}

// The operator's command taken since the last cycle (OnCommand checked it against the phase).
void MissionManager::ApplyCommand(Command c, const StateIn& s, CycleOutputs* out) {
  if (c == Command::kAbort) {
    Abort("operator", out, /*vision_ok=*/true);
  } else if (c == Command::kPause) {
    m_paused_from = m_phase;
    out->requests.push_back({VehicleRequest::Kind::kHold, -1, s.p_inertial_m, kNaN, 0});
    Enter(Phase::kPaused, "paused by the operator", out);
  } else if (c == Command::kBegin && m_phase == Phase::kPaused) {
    // Resume: the waypoint flown when paused, again.
    SendWaypoint(m_target, m_target_yaw_rad, m_target_speed_mps, out);
    Enter(m_paused_from, "resumed", out);
  } else if (c == Command::kBegin) {
    const double h = m_options.takeoff_height_m > 0 ? m_options.takeoff_height_m
                                                    : -m_plan.waypoints.front().p_inertial_m.z();
    SendWaypoint(Eigen::Vector3d(s.p_inertial_m.x(), s.p_inertial_m.y(), GroundD() - h), kNaN, 0,
                 out);
    Enter(Phase::kTakeoff, "take-off to " + Metres(h), out);
  } else if (c == Command::kApprove || c == Command::kReject) {
    ResolveReview(c == Command::kApprove, "approved by the operator", out);
  }
}

// Steps 8–10 over a glide step's viewpoint (LandingSettings::reverify_glide_steps): the
// newest pair (with the state of its exposure) goes to SLAD with the site to check, the vehicle
// hovering on vision; true while the glide is held (the analysis, or the move to a new site).
bool MissionManager::ReverifyAtGlideStep(TimeUs now_us, CycleOutputs* out) {
  if (!m_plan.landing.reverify_glide_steps ||
      m_glide_height_m < m_plan.landing.reverify_min_height_m ||
      m_verified_height_m == m_glide_height_m || !m_site)
    return false;
  if (!m_reverifying) {
    SiteRequest req;
    if (m_finder->busy() || !TakePicture(now_us, m_phase_since_us, &req)) return true;
    req.check_inertial_m = *m_site;
    if (Status st = m_finder->Submit(req); !st) {
      out->events.push_back("re-verification not started (" + st.error().message + "); gliding on");
      m_verified_height_m = m_glide_height_m;
      return false;
    }
    m_reverifying = true;
    m_answer_due_us = now_us + SecondsToUs(m_options.analysis_latency_s);
    out->events.push_back("SLAD re-verifies the site from " + Metres(m_glide_height_m));
    return true;
  }
  std::optional<SiteAnswer> answer;
  if (!m_options.deterministic)
    answer = m_finder->Poll();
  else if (now_us >= m_answer_due_us)
    answer = m_finder->Wait(120'000);
  if (!answer) return true;
  m_reverifying = false;
  m_verified_height_m = m_glide_height_m;
  m_last_slad = *answer;
  if (m_decisions.size() < 64) m_decisions.push_back(*answer);
  out->slad = *answer;
  if (!answer->ok || !answer->check_seen) {
    out->events.push_back(
        "re-verification: " +
        (answer->ok ? std::string("SLAD saw under half of the site's footprint") : answer->error) +
        "; gliding on");
    return false;
  }
  const double need_m = m_plan.landing.reverify_min_clearance_m;
  if (answer->check_safe && answer->check_clearance_m >= need_m) {
    out->events.push_back("SLAD re-verified the site (" + Metres(answer->check_clearance_m) +
                          " clear)");
    return false;
  }
  if (answer->site.found && answer->site.clearance_m >= need_m && MoveToNewSite(*answer, out))
    return true;
  Abort("SLAD from " + Metres(m_glide_height_m) + ": the site is not safe (" +
            Metres(answer->check_clearance_m) + " clear) and no other can be taken",
        out, /*vision_ok=*/true);
  return true;
}

std::optional<Eigen::Vector2d> MissionManager::TrackedPixelAt(TimeUs t_us) const {
  const std::size_t n = std::min(m_tracked_px_end, m_tracked_px.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto& [t, px] = m_tracked_px[(m_tracked_px_end - 1 - i) % m_tracked_px.size()];
    if (t == t_us) return px;
  }
  return std::nullopt;
}

// The site judged unsafe from lower down, SLAD's new one taken without a jump: the tracker on
// its feature in the re-verification picture (catching up through the frame ring), MPE's landing
// point moved there relative to the vehicle's position from the old one (§3.3), and the vehicle
// over the new site's viewpoint at the same height before the glide goes on.
bool MissionManager::MoveToNewSite(const SiteAnswer& answer, CycleOutputs* out) {
  const auto state = StateAt(answer.exposure_t_us);
  const auto old_px = TrackedPixelAt(answer.exposure_t_us);
  if (!state || !old_px) return false;
  if (!m_tracker->Initialize(answer.left, answer.site_left_px)) {
    (void)m_tracker->Initialize(answer.left, *old_px);  // back on the old feature
    return false;
  }
  const mpe::MpeEstimate e = m_mpe->ReinitialiseLandingPoint(answer.exposure_t_us, *old_px,
                                                             m_tracker->initial_px(), m_now_us);
  if (!e.valid) {
    (void)m_tracker->Initialize(answer.left, *old_px);
    return false;
  }
  m_tracked_frame_t_us = answer.exposure_t_us;
  m_previous_frame_state = *state;
  m_site = answer.site_inertial_m;
  const Eigen::Vector2d vp = mpe::ViewpointNorthEast(m_site->head<2>(), m_glide_height_m,
                                                     m_landing_yaw_rad, m_rig.camera_pitch_rad);
  SendWaypoint(Eigen::Vector3d(vp.x(), vp.y(), m_site->z() - m_glide_height_m), m_landing_yaw_rad,
               m_options.glide_speed_mps, out);
  out->events.push_back("SLAD from " + Metres(m_glide_height_m) + ": the site is not safe (" +
                        Metres(answer.check_clearance_m) + " clear); moving to the new site " +
                        NorthEastText(m_site->head<2>()) + ", tracker and MPE re-initialised");
  return true;
}

// Over a survey viewpoint: at approve_all the first is step 1's review of the nominal point in
// view (once); then the settle before the picture.
void MissionManager::ArriveAtSurvey(CycleOutputs* out) {
  if (m_autonomy == AutonomyLevel::kApproveAll && m_search_index == 0 && !m_nominal_reviewed) {
    m_nominal_reviewed = true;
    StartReview(Review::kNominalPoint,
                "the nominal landing point " + NorthEastText(m_search_centre) + " in view", out);
    return;
  }
  SettleForSurvey(out);
}

void MissionManager::SettleForSurvey(CycleOutputs* out) {
  m_settle_until_us = m_now_us + SecondsToUs(m_options.settle_s);
  Enter(Phase::kSurveySettle, "hovering for the survey picture", out);
}

void MissionManager::StartReview(Review kind, const std::string& what, CycleOutputs* out) {
  m_review = kind;
  Enter(Phase::kReview,
        what + " awaits approval (" +
            (m_approval_timeout_s > 0
                 ? "timeout " + std::to_string(static_cast<int>(m_approval_timeout_s)) + " s"
                 : std::string("no timeout")) +
            ")",
        out);
}

void MissionManager::ResolveReview(bool approved, const std::string& how, CycleOutputs* out) {
  const Review review = m_review;
  m_review = Review::kNone;
  switch (review) {
    case Review::kNominalPoint:
      if (!approved) {
        Abort("the operator rejected the landing area", out);
        return;
      }
      out->events.push_back("landing area " + how);
      SettleForSurvey(out);
      return;
    case Review::kSite:
      if (!approved) {
        m_tracking = false;
        out->events.push_back("site rejected by the operator");
        NextSearchPoint(out);
        return;
      }
      out->events.push_back("site " + how);
      m_site = m_pending_site->site_inertial_m;
      m_site_exposure_t_us = m_pending_site->exposure_t_us;
      FlyToCentre(out);
      return;
    case Review::kVisionSwitch:
      if (!approved) {
        Abort("the operator refused the switch to vision navigation", out);
        return;
      }
      // Back to the centring, on GPS still: the next gated estimate switches.
      m_vision_approved = true;
      m_centre_arrived_us.reset();
      Enter(Phase::kCentre, "switch to vision navigation " + how + "; at the next gated fix", out);
      return;
    case Review::kNone:
      return;
  }
}

bool MissionManager::cameras_wanted() const {
  if (m_tracking) return true;
  const Phase p = m_phase == Phase::kPaused ? m_paused_from : m_phase;
  switch (p) {
    case Phase::kSurveySettle:
      return m_now_us >= m_settle_until_us - kCameraLeadUs;
    case Phase::kAnalysing:  // the tracker, if SLAD finds a site, starts from these frames
    case Phase::kReview:
    case Phase::kCentre:
    case Phase::kGlide:
    case Phase::kFinal:
      return true;
    default:
      return false;
  }
}

// A stereo pair exposed at or after not_before_us with the navigation's state of its exposure,
// for the site finder: the newest frame, kept until its state has arrived (the state may come
// later than the images: §3.4) for at most a second, then a newer one. False: not yet.
bool MissionManager::TakePicture(TimeUs now_us, TimeUs not_before_us, SiteRequest* req) {
  if (m_picture_t_us >= 0 && now_us - m_picture_t_us > 1'000'000) m_picture_t_us = -1;
  if (m_picture_t_us < 0) {
    if (m_frame_t_us < not_before_us) return false;
    m_left.copyTo(m_picture_left);
    m_right.copyTo(m_picture_right);
    m_picture_t_us = m_frame_t_us;
  }
  const auto state = StateAt(m_picture_t_us);
  if (!state) return false;
  req->exposure_t_us = m_picture_t_us;
  req->left = m_picture_left;
  req->right = m_picture_right;
  req->attitude = state->attitude;
  req->p_body_inertial_m = state->p_inertial_m;
  m_picture_t_us = -1;
  return true;
}

// Step 5's picture: after the settle, submitted to the site finder.
Status MissionManager::SubmitSurveyPicture(TimeUs now_us, CycleOutputs* out) {
  if (now_us < m_settle_until_us) return Status::Ok();
  SiteRequest req;
  if (!TakePicture(now_us, m_settle_until_us, &req)) return Status::Ok();
  if (Status st = m_finder->Submit(req); !st) return st;
  m_answer_due_us = now_us + SecondsToUs(m_options.analysis_latency_s);
  Enter(Phase::kAnalysing, "stereo and SLAD on the picture", out);
  return Status::Ok();
}

// The phase's next decision (the landing procedure's steps).
Status MissionManager::Advance(TimeUs now_us, CycleOutputs* out) {
  const bool arrived = m_achieved.has_value();
  switch (m_phase) {
    case Phase::kTakeoff:
    case Phase::kWaypoints: {
      if (!arrived) break;
      if (m_phase == Phase::kWaypoints && !m_hovering && m_next_waypoint > 0 &&
          m_plan.waypoints[m_next_waypoint - 1].hover_s > 0) {
        m_hovering = true;
        m_hover_until_us = now_us + SecondsToUs(m_plan.waypoints[m_next_waypoint - 1].hover_s);
      }
      if (m_hovering && now_us < m_hover_until_us) break;
      m_hovering = false;
      if (m_phase == Phase::kWaypoints && m_plan.waypoints[m_next_waypoint - 1].land) {
        BeginLanding(out);
        break;
      }
      const MissionWaypoint& wp = m_plan.waypoints[m_next_waypoint++];
      SendWaypoint(wp.p_inertial_m, wp.yaw_rad, wp.speed_mps, out);
      Enter(Phase::kWaypoints, "to waypoint " + std::to_string(wp.id), out);
      break;
    }
    case Phase::kSpiral:
      if (arrived) NextSpiralWaypoint(out);
      break;
    case Phase::kSurveyFly:
      if (arrived) ArriveAtSurvey(out);
      break;
    case Phase::kSurveySettle:
      PALACE_RETURN_IF_ERROR(SubmitSurveyPicture(now_us, out));
      break;
    case Phase::kAnalysing: {
      std::optional<SiteAnswer> answer;
      if (m_options.deterministic) {
        if (now_us >= m_answer_due_us) {
          answer = m_finder->Wait(120'000);
          if (!answer) return MakeError(ErrorCode::kTimeout, "site analysis took over 120 s");
        }
      } else {
        answer = m_finder->Poll();
      }
      if (answer) OnAnswer(*answer, out);
      break;
    }
    case Phase::kReview:
      if (m_approval_timeout_s > 0 &&
          now_us - m_phase_since_us >= SecondsToUs(m_approval_timeout_s))
        ResolveReview(true, "taken: no answer from the operator", out);
      break;
    case Phase::kCentre:
      if (!arrived) break;
      if (m_vision_pending) {
        // Over the viewpoint the site is at the image centre, under the laser: its estimates
        // should pass the gate within the fix gap, or the ground there is not as SLAD saw it.
        if (!m_centre_arrived_us) m_centre_arrived_us = now_us;
        if (Recentre(now_us, out)) break;
        if (now_us - *m_centre_arrived_us > SecondsToUs(m_options.max_fix_gap_s))
          Abort("the laser never met the site's plane (MPE's laser gate)", out);
        break;
      }
      if (m_options.vision_hover_s > 0 && !m_hovering) {
        m_hovering = true;
        m_hover_until_us = now_us + SecondsToUs(m_options.vision_hover_s);
        out->events.push_back("hovering on vision for " +
                              std::to_string(static_cast<int>(m_options.vision_hover_s)) + " s");
      }
      if (m_hovering && now_us < m_hover_until_us) break;
      m_hovering = false;
      NextGlideStep(out);
      break;
    case Phase::kGlide:
      if (arrived && !ReverifyAtGlideStep(now_us, out)) NextGlideStep(out);
      break;
    case Phase::kAbortReverse:
      if (!arrived) break;
      out->events.push_back("abort: back where GPS was left; on GPS again");
      AbortOnGps("the descent reversed on vision", out);
      break;
    case Phase::kAbortClimb:
      if (!arrived) break;
      SendWaypoint(m_plan.rally_p_inertial_m, kNaN, m_options.approach_speed_mps, out);
      Enter(Phase::kAbortFly, "to the rally point", out);
      break;
    case Phase::kAbortFly:
      if (!arrived) break;
      Enter(Phase::kAborted, "at the rally point, waiting", out);
      break;
    default:
      break;
  }
  return Status::Ok();
}

Status MissionManager::Cycle(TimeUs now_us, CycleOutputs* out) {
  out->requests.clear();
  out->estimate.reset();
  out->vision_navigation.reset();
  out->nav_reason.clear();
  out->slad.reset();
  out->tracker.reset();
  out->heading.reset();
  out->events.clear();
  m_now_us = now_us;
  if (m_state_count == 0) return Status::Ok();  // nothing known yet
  const StateIn& s = m_states[(m_state_count - 1) % m_states.size()];

  if (m_pending_command) {
    const Command c = *m_pending_command;
    m_pending_command.reset();
    ApplyCommand(c, s, out);
  }
  if (m_relay && m_phase == Phase::kPaused) {
    SendWaypoint(m_relay->p_inertial_m, m_relay->yaw_rad, m_relay->speed_mps, out);
    out->events.push_back("manual waypoint relayed");
    m_relay.reset();
  }

  // Touchdown ends everything.
  if (m_status && m_status->touched_down && !m_touchdown) {
    m_touchdown = m_status;
    m_on_vision = false;
    Enter(Phase::kLanded,
          std::string("touchdown at ") + NorthEastText(m_status->touchdown_p_inertial_m.head<2>()) +
              (m_status->touchdown_hazard ? " ON A HAZARD" : ""),
          out);
    return Status::Ok();
  }
  // Step 11: below the constant-estimate height no more fixes (the feature is too near to
  // track); the vehicle holds the estimate it has and dead-reckons to touchdown.
  if (m_tracking && (m_phase != Phase::kFinal || FixesInFinalDescent())) TrackFrames(now_us, out);
  // Watchdogs: the centring on GPS waiting for a gated estimate, and the final descent, are
  // bounded (a vehicle that never arrives or never touches down is not left hovering).
  const TimeUs in_phase_us = now_us - m_phase_since_us;
  if (m_vision_pending && m_phase == Phase::kCentre &&
      in_phase_us > SecondsToUs(m_options.max_centring_s)) {
    Abort("no estimate passed the laser gate in " +
              std::to_string(static_cast<int>(m_options.max_centring_s)) + " s of centring",
          out);
    return Status::Ok();
  }
  if (m_phase == Phase::kFinal && in_phase_us > SecondsToUs(m_options.max_final_descent_s)) {
    Abort("no touchdown in " + std::to_string(static_cast<int>(m_options.max_final_descent_s)) +
              " s of final descent",
          out);
    return Status::Ok();
  }
  // Above the final descent the laser must see the ground well below: a glide step that puts
  // the vehicle within min_glide_height_m of what is under it is an estimate gone wrong (a
  // tracker slip the gate did not catch), and climbing away is the safe action.
  if ((m_phase == Phase::kCentre || m_phase == Phase::kGlide) &&
      m_height_m < m_options.min_glide_height_m) {
    Abort("the laser says " + Metres(m_height_m) + " above the ground in the " +
              PhaseName(m_phase) + " (the estimate is wrong)",
          out);
    return Status::Ok();
  }
  // On vision the vehicle dead-reckons between fixes; a gap longer than max_fix_gap_s (no
  // frames, no laser range or no attitude for the images) is an abort on GPS, not a guess.
  if (m_on_vision && m_phase != Phase::kFinal && m_phase != Phase::kLanded &&
      now_us - m_last_fix_us > SecondsToUs(m_options.max_fix_gap_s)) {
    Abort("no vision fix for " + std::to_string(UsToSeconds(now_us - m_last_fix_us)).substr(0, 3) +
              " s (" + MissingInputs(now_us) + ")",
          out);
    return Status::Ok();
  }

  return Advance(now_us, out);
}

}  // namespace palace::mission
