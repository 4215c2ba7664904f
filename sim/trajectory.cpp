#include "palace/sim/trajectory.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "deterministic_random.hpp"

namespace palace::sim {
namespace {

constexpr const char* kHeader = "t_s,north_m,east_m,down_m,roll_deg,pitch_deg,yaw_deg";
constexpr int kColumns = 7;
const char* const kColumnNames[kColumns] = {"t_s",      "north_m",   "east_m", "down_m",
                                            "roll_deg", "pitch_deg", "yaw_deg"};

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

// Exponentially correlated noise: x ← a x + σ √(1 − a²) n keeps the variance σ².
class GaussMarkov {
 public:
  GaussMarkov(double sigma, double tau_s, double dt_s)
      : m_a(std::exp(-dt_s / tau_s)), m_sigma(sigma) {}
  double Step(internal::DeterministicRandom* random) {
    m_x = m_a * m_x + m_sigma * std::sqrt(1.0 - m_a * m_a) * random->Normal();
    return m_x;
  }
  void Start(internal::DeterministicRandom* random) { m_x = m_sigma * random->Normal(); }

 private:
  double m_a, m_sigma, m_x = 0;
};

class TurbulenceGenerator {
 public:
  TurbulenceGenerator(const Turbulence& t, double dt_s, std::uint64_t seed)
      : m_random(internal::MixSeed(seed, 0)),
        m_position{GaussMarkov(t.level * t.position_sigma_m, t.position_tau_s, dt_s),
                   GaussMarkov(t.level * t.position_sigma_m, t.position_tau_s, dt_s),
                   GaussMarkov(0.5 * t.level * t.position_sigma_m, t.position_tau_s, dt_s)},
        m_attitude{GaussMarkov(t.level * t.attitude_sigma_rad, t.attitude_tau_s, dt_s),
                   GaussMarkov(t.level * t.attitude_sigma_rad, t.attitude_tau_s, dt_s),
                   GaussMarkov(0.5 * t.level * t.attitude_sigma_rad, t.attitude_tau_s, dt_s)} {
    for (auto& g : m_position)
      g.Start(&m_random);
    for (auto& g : m_attitude)
      g.Start(&m_random);
  }
  // Adds one step of disturbance to a nominal pose.
  VehiclePose Disturb(const VehiclePose& nominal) {
    VehiclePose p = nominal;
    for (int i = 0; i < 3; ++i)
      p.p_inertial_m(i) += m_position[i].Step(&m_random);
    p.attitude.roll_rad += m_attitude[0].Step(&m_random);
    p.attitude.pitch_rad += m_attitude[1].Step(&m_random);
    p.attitude.yaw_rad += m_attitude[2].Step(&m_random);
    return p;
  }

 private:
  internal::DeterministicRandom m_random;
  GaussMarkov m_position[3];
  GaussMarkov m_attitude[3];
};

Status CheckCommon(double rate_hz, const Turbulence& t, const char* what) {
  if (!(rate_hz > 0 && rate_hz <= 1000))
    return MakeError(ErrorCode::kInvalidArgument,
                     std::string(what) + ": rate must be in (0, 1000] Hz");
  if (!(t.level >= 0 && t.level <= 5))
    return MakeError(ErrorCode::kInvalidArgument,
                     std::string(what) + ": turbulence level must be in [0, 5]");
  if (!(t.position_tau_s > 0 && t.attitude_tau_s > 0))
    return MakeError(ErrorCode::kInvalidArgument,
                     std::string(what) + ": turbulence correlation times must be > 0");
  return Status::Ok();
}

}  // namespace

Expected<Trajectory> ParseTrajectoryCsv(const std::string& text, const std::string& source_name) {
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  Trajectory out;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const std::string where = source_name + ": line " + std::to_string(line_no) + ": ";
    if (!header_seen) {
      std::string compact;
      for (char c : trimmed)
        if (c != ' ') compact += c;
      if (compact != kHeader)
        return MakeError(ErrorCode::kParseError,
                         where + "the header must be '" + std::string(kHeader) + "'");
      header_seen = true;
      continue;
    }
    std::istringstream fields(trimmed);
    std::string field;
    double v[kColumns];
    int n = 0;
    bool extra = false;
    while (std::getline(fields, field, ',')) {
      if (n == kColumns) {
        extra = true;
        break;
      }
      const std::string f = Trim(field);
      char* end = nullptr;
      v[n] = std::strtod(f.c_str(), &end);
      if (f.empty() || *end != '\0' || !std::isfinite(v[n]))
        return MakeError(ErrorCode::kParseError,
                         where + kColumnNames[n] + ": not a finite number ('" + f + "')");
      ++n;
    }
    if (n != kColumns || extra)
      return MakeError(ErrorCode::kParseError,
                       where + "needs exactly " + std::to_string(kColumns) + " values");
    TrajectorySample s;
    s.t_s = v[0];
    s.pose.p_inertial_m = Eigen::Vector3d(v[1], v[2], v[3]);
    s.pose.attitude = {DegToRad(v[4]), DegToRad(v[5]), DegToRad(v[6])};
    if (!out.empty() && !(s.t_s > out.back().t_s))
      return MakeError(ErrorCode::kParseError, where + "t_s must increase");
    if (Status st = ValidatePose(s.pose); !st)
      return MakeError(ErrorCode::kInvalidArgument, where + st.error().message);
    out.push_back(s);
  }
  if (!header_seen) return MakeError(ErrorCode::kParseError, source_name + ": empty (no header)");
  if (out.empty()) return MakeError(ErrorCode::kParseError, source_name + ": no poses");
  return out;
}

Expected<Trajectory> ReadTrajectoryCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) return MakeError(ErrorCode::kIoError, path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseTrajectoryCsv(ss.str(), path);
}

std::string TrajectoryToCsv(const Trajectory& trajectory) {
  std::string out = std::string(kHeader) + "\n";
  char buf[256];
  for (const auto& s : trajectory) {
    const auto& p = s.pose.p_inertial_m;
    std::snprintf(buf, sizeof(buf), "%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", s.t_s, p.x(), p.y(),
                  p.z(), RadToDeg(s.pose.attitude.roll_rad), RadToDeg(s.pose.attitude.pitch_rad),
                  RadToDeg(s.pose.attitude.yaw_rad));
    out += buf;
  }
  return out;
}

Expected<Trajectory> HoverTrajectory(const HoverOptions& o) {
  PALACE_RETURN_IF_ERROR(CheckCommon(o.rate_hz, o.turbulence, "hover"));
  if (!(o.duration_s > 0 && o.duration_s <= 3600))
    return MakeError(ErrorCode::kInvalidArgument, "hover: duration must be in (0, 3600] s");
  VehiclePose nominal;
  nominal.p_inertial_m = o.center_ned_m;
  nominal.attitude.yaw_rad = o.yaw_rad;
  PALACE_RETURN_IF_ERROR(ValidatePose(nominal));
  const double dt = 1.0 / o.rate_hz;
  TurbulenceGenerator turbulence(o.turbulence, dt, o.seed);
  Trajectory out;
  const int frames = static_cast<int>(std::floor(o.duration_s * o.rate_hz + 1e-9)) + 1;
  for (int i = 0; i < frames; ++i)
    out.push_back({i * dt, turbulence.Disturb(nominal)});
  return out;
}

Expected<Trajectory> GlideSlopeTrajectory(const GlideOptions& o) {
  PALACE_RETURN_IF_ERROR(CheckCommon(o.rate_hz, o.turbulence, "glide"));
  if (!(o.glide_slope_rad > 0 && o.glide_slope_rad <= DegToRad(90)))
    return MakeError(ErrorCode::kInvalidArgument, "glide: slope must be in (0, 90] deg");
  if (!(o.speed_mps > 0 && o.speed_mps <= 30))
    return MakeError(ErrorCode::kInvalidArgument, "glide: speed must be in (0, 30] m/s");
  const double start_height = -o.start_ned_m.z();
  if (!(o.final_height_m > 0 && start_height > o.final_height_m))
    return MakeError(ErrorCode::kInvalidArgument,
                     "glide: the start must be higher than the final height (> 0)");
  // The approach direction from the target towards the start, on the ground plane.
  Eigen::Vector2d away = o.start_ned_m.head<2>() - o.target_ne_m;
  if (away.norm() < 1e-6) away = Eigen::Vector2d(-1, 0);
  away.normalize();
  const double yaw = std::atan2(-away.y(), -away.x());  // facing the target
  auto on_slope = [&](double height) {
    const Eigen::Vector2d ne = o.target_ne_m + away * (height / std::tan(o.glide_slope_rad));
    return Eigen::Vector3d(ne.x(), ne.y(), -height);
  };
  const Eigen::Vector3d a = on_slope(start_height), b = on_slope(o.final_height_m);
  const double length = (b - a).norm(), dt = 1.0 / o.rate_hz;
  TurbulenceGenerator turbulence(o.turbulence, dt, o.seed);
  Trajectory out;
  // The last frame is at the final height exactly.
  const int frames = static_cast<int>(std::ceil(length / o.speed_mps / dt - 1e-9)) + 1;
  for (int i = 0; i < frames; ++i) {
    const double s = std::min(1.0, i * dt * o.speed_mps / length);
    VehiclePose nominal;
    nominal.p_inertial_m = a + s * (b - a);
    nominal.attitude.yaw_rad = yaw;
    out.push_back({i * dt, turbulence.Disturb(nominal)});
  }
  return out;
}

}  // namespace palace::sim
