#include "palace/sim_mission/mission_run.hpp"

#include <fstream>

#include "palace/bus/log_recorder.hpp"
#include "palace/position_estimate_t.hpp"
#include "palace/sim/landing_truth.hpp"
#include "palace/sim/stereo_rig.hpp"
#include "palace/sim_bus/sim_bus.hpp"

namespace palace::sim_mission {
namespace {

// Compares each vision estimate with the truth at its exposure (a ring of the truth per step).
class EstimateJudge {
 public:
  EstimateJudge(lcm::LCM* lcm, const sim::Simulation* sim, std::vector<EstimateError>* out)
      : m_sim(sim), m_out(out) {
    m_subscription = lcm->subscribe("PALACE_POSITION_ESTIMATE", &EstimateJudge::OnEstimate, this);
    m_lcm = lcm;
  }
  ~EstimateJudge() { m_lcm->unsubscribe(m_subscription); }
  void Record() {
    m_ring[static_cast<std::size_t>(m_count % m_ring.size())] = {m_sim->t_us(),
                                                                 m_sim->truth().p_inertial_m};
    m_nav_error[static_cast<std::size_t>(m_count % m_ring.size())] =
        m_sim->navigation().p_inertial_m - m_sim->truth().p_inertial_m;
    ++m_count;
  }
  // The navigation's error (navigation − truth) at t_us, if still in the ring.
  std::optional<Eigen::Vector3d> NavErrorAt(TimeUs t_us) const {
    for (std::int64_t i = 0; i < std::min<std::int64_t>(m_count, m_ring.size()); ++i) {
      const std::size_t k = static_cast<std::size_t>((m_count - 1 - i) % m_ring.size());
      if (m_ring[k].first == t_us) return m_nav_error[k];
    }
    return std::nullopt;
  }

 private:
  void OnEstimate(const lcm::ReceiveBuffer*, const std::string&,
                  const palace::position_estimate_t* m) {
    for (std::int64_t i = 0; i < std::min<std::int64_t>(m_count, m_ring.size()); ++i) {
      const auto& [t_us, p] = m_ring[static_cast<std::size_t>((m_count - 1 - i) % m_ring.size())];
      if (t_us != m->utime) continue;
      const Eigen::Vector3d e =
          Eigen::Vector3d(m->p_inertial_m[0], m->p_inertial_m[1], m->p_inertial_m[2]) - p;
      const auto ground = m_sim->SurfaceD(p.head<2>());
      m_out->push_back({UsToSeconds(t_us), ground ? *ground - p.z() : 0.0, e.head<2>().norm(),
                        e.z(), e.x(), e.y()});
      return;
    }
  }
  lcm::LCM* m_lcm;
  const sim::Simulation* m_sim;
  std::vector<EstimateError>* m_out;
  lcm::Subscription* m_subscription;
  std::array<std::pair<TimeUs, Eigen::Vector3d>, 1000> m_ring{};
  std::array<Eigen::Vector3d, 1000> m_nav_error{};
  std::int64_t m_count = 0;
};

// The truth's attitude every 0.1 s and ground track every 0.5 s.
void RecordTruth(const sim::Simulation& s, MissionRunResult* r) {
  if (s.step() % 10 == 0) {
    const EulerAngles a =
        EulerFromRInertialFromBody(s.truth().q_inertial_from_body.toRotationMatrix());
    r->attitude.emplace_back(UsToSeconds(s.t_us()), a.roll_rad, a.pitch_rad);
  }
  if (s.step() % 50 == 0) {
    const auto ground = s.SurfaceD(s.truth().p_inertial_m.head<2>());
    r->track.emplace_back(UsToSeconds(s.t_us()), s.truth().p_inertial_m.x(),
                          s.truth().p_inertial_m.y(),
                          ground ? *ground - s.truth().p_inertial_m.z() : 0.0);
  }
}

// The truth's clearance round a touchdown point: the landing truth on a 16 m square, 0.1 m cells
// (a hazard farther than 8 m counts as 8 m away).
std::optional<double> ClearanceAt(const sim::World& world, const Eigen::Vector2d& ne_m) {
  sim::TruthGrid grid;
  grid.center_ne_m = ne_m;
  grid.size_m = 16;
  grid.cell_m = 0.1;
  const auto truth = sim::ComputeLandingTruth(world, sim::LanderSpec{}, grid);
  int row = 0, col = 0;
  if (!truth || !truth->CellAt(ne_m, &row, &col)) return std::nullopt;
  if (!truth->safe.at<std::uint8_t>(row, col)) return 0.0;
  return std::min(8.0, static_cast<double>(truth->distance_to_hazard_m.at<float>(row, col)));
}

// What the run ended with: the touchdown against the site, the events, the SLAD answers.
void FinishResult(const sim::World& world, const sim::Simulation& s,
                  const mission::MissionNode& node, MissionRunResult* r) {
  const mission::MissionManager& m = node.manager();
  r->end_s = UsToSeconds(s.t_us());
  if (const auto& td = s.status().touchdown) {
    r->landed = true;
    r->touchdown_hazard = td->hazard;
    r->touchdown_p_inertial_m = td->pose.p_inertial_m;
    r->touchdown_speed_mps = td->vertical_speed_mps;
    r->touchdown_clearance_m = ClearanceAt(world, r->touchdown_p_inertial_m.head<2>());
  }
  r->site_inertial_m = m.site_inertial_m();
  if (r->landed && r->site_true_inertial_m)
    r->touchdown_error_m =
        (r->touchdown_p_inertial_m.head<2>() - r->site_true_inertial_m->head<2>()).norm();
  for (const auto& [t_us, line] : node.events())
    r->events.emplace_back(UsToSeconds(t_us), line);
  r->timing = node.timing();
  r->slad_decisions = m.slad_decisions();
  for (const mission::SiteAnswer& a : r->slad_decisions)
    if (a.site.found && r->site_inertial_m && a.exposure_t_us == m.site_exposure_t_us())
      r->site_px = a.site_left_px;
  r->vehicle_rejections = s.status().rejected_count;
}

}  // namespace

namespace {

// MissionRunOptions' operator who answers each review after a delay. One answer a review: the
// phase stays kReview until the next cycle takes the command, and one review can follow another
// in the same cycle (a new step is a new review).
class ReviewOperator {
 public:
  explicit ReviewOperator(const MissionRunOptions& options) : m_options(options) {}
  Status Step(mission::MissionManager& m, TimeUs t_us) {
    if (m.phase() != mission::Phase::kReview) {
      m_since_us = -1;
      return Status::Ok();
    }
    if (m_options.review_answer_delay_s < 0) return Status::Ok();
    if (m_since_us < 0 || m_step != m.step()) {
      m_since_us = t_us;
      m_step = m.step();
      m_answered = false;
    }
    if (m_answered || t_us - m_since_us < SecondsToUs(m_options.review_answer_delay_s))
      return Status::Ok();
    const mission::Command answer = m_count < m_options.review_answers.size()
                                        ? m_options.review_answers[m_count]
                                        : mission::Command::kApprove;
    PALACE_RETURN_IF_ERROR(m.OnCommand(answer, t_us));
    ++m_count;
    m_answered = true;
    return Status::Ok();
  }

 private:
  const MissionRunOptions& m_options;
  TimeUs m_since_us = -1;  // when the review being timed began; -1: none
  int m_step = 0;          // its step (1, 5, 7)
  bool m_answered = false;
  std::size_t m_count = 0;  // answers given
};

// The run's bus as an LCM log, each message at its simulated time; null without a path.
Expected<std::unique_ptr<bus::LogRecorder>> Recorder(lcm::LCM* lcm, const std::string& path,
                                                     const sim::Simulation& s) {
  if (path.empty()) return std::unique_ptr<bus::LogRecorder>();
  return bus::LogRecorder::Create(lcm, path, [&s] { return s.t_us(); });
}

}  // namespace

Expected<MissionRunResult> RunSimulatedMission(const sim::World& world,
                                               const mission::MissionPlan& plan,
                                               const MissionRunOptions& options) {
  sim::SimulationOptions so = options.simulation;
  if (!so.rig) {
    auto rig = sim::DefaultStereoRigOfSize(320, 240);
    if (!rig) return rig.error();
    so.rig = *rig;
  }
  lcm::LCM lcm("memq://");
  if (!lcm.good()) return MakeError(ErrorCode::kFailedPrecondition, "memq:// LCM failed");
  auto simulation = sim::Simulation::Create(world, so);
  if (!simulation) return simulation.error();
  sim::Simulation& s = **simulation;
  auto bus = sim_bus::SimBus::Create(&lcm, &s, sim_bus::SimBusOptions{});
  if (!bus) return bus.error();
  const sim::StereoRig& rig = *so.rig;
  const mission::RigGeometry geometry{rig.left, rig.right, sim::TBodyFromRig(rig),
                                      rig.camera_pitch_rad};
  mission::MissionManagerOptions mo = options.manager;
  mo.deterministic = true;
  mo.site_finder.keep_maps = true;  // the report shows SLAD's map at each decision
  auto manager = mission::MissionManager::Create(plan, geometry, mo);
  if (!manager) return manager.error();
  mission::MissionNodeOptions no;
  no.verbose = options.verbose;
  auto recorder = Recorder(&lcm, options.lcm_log, s);
  if (!recorder) return recorder.error();
  auto node = mission::MissionNode::Create(&lcm, std::move(*manager), no);
  if (!node) return node.error();
  PALACE_RETURN_IF_ERROR((*bus)->server().WaitForClients(1, 5'000'000));
  std::ofstream truth;
  if (!options.truth_csv.empty()) {
    truth.open(options.truth_csv);
    if (!truth) return MakeError(ErrorCode::kInvalidArgument, options.truth_csv + ": cannot write");
    sim::Simulation::WriteTruthHeader(truth);
  }

  MissionRunResult r;
  EstimateJudge judge(&lcm, &s, &r.estimate_errors);
  mission::MissionManager& m = (*node)->manager();
  mission::Phase last = mission::Phase::kIdle;
  std::optional<Eigen::Vector3d> site_nav_error;  // the navigation's error at the site's picture
  const auto nav_error_since_site = [&]() -> std::optional<Eigen::Vector2d> {
    if (!site_nav_error) return std::nullopt;
    const Eigen::Vector3d e = s.navigation().p_inertial_m - s.truth().p_inertial_m;
    return (e - *site_nav_error).head<2>();
  };
  const TimeUs end_us = SecondsToUs(options.timeout_s);
  ReviewOperator reviewer{options};
  while (true) {
    judge.Record();
    if (truth.is_open()) s.WriteTruthRow(truth);
    RecordTruth(s, &r);
    for (const auto& [t_s, command] : options.commands)
      if (std::abs(UsToSeconds(s.t_us()) - t_s) < 0.5 * UsToSeconds(s.options().step_us))
        if (Status st = m.OnCommand(command, s.t_us()); !st)
          r.events.emplace_back(UsToSeconds(s.t_us()),
                                "command " + std::string(mission::CommandName(command)) +
                                    " refused: " + st.error().message);
    PALACE_RETURN_IF_ERROR(reviewer.Step(m, s.t_us()));
    PALACE_RETURN_IF_ERROR((*bus)->RunStep());
    if (m.site_inertial_m() && !r.site_true_inertial_m) {
      // Where the chosen site is on the ground: SLAD placed it from the navigation position at
      // its picture, so the navigation's error then is taken out.
      const auto error = judge.NavErrorAt(m.site_exposure_t_us());
      if (error) {
        r.site_true_inertial_m = *m.site_inertial_m() - *error;
        site_nav_error = *error;
      }
    }
    if (m.phase() != last) {
      last = m.phase();
      if (last == mission::Phase::kFinal) r.final_nav_error_ne_m = nav_error_since_site();
      r.phases.emplace_back(UsToSeconds(s.t_us()), mission::PhaseName(last));
    }
    if (!(*node)->failure().empty()) {
      r.failure = (*node)->failure();
      break;
    }
    if (m.phase() == mission::Phase::kLanded || s.status().touchdown) break;
    if (m.phase() == mission::Phase::kAborted) {
      r.aborted = true;
      break;
    }
    if (s.t_us() >= end_us) {
      r.timed_out = true;
      break;
    }
  }
  if (s.status().touchdown && m.site_inertial_m()) {
    // The loop ends on the step of the contact: the navigation is the touchdown's.
    r.touchdown_nav_error_ne_m = nav_error_since_site();
    r.touchdown_control_ne_m = (s.navigation().p_inertial_m - *m.site_inertial_m()).head<2>();
  }
  FinishResult(world, s, **node, &r);
  if (*recorder && !(*recorder)->failure().empty() && r.failure.empty())
    r.failure = (*recorder)->failure();
  return r;
}

}  // namespace palace::sim_mission
