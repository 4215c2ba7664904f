#include "track/sequence_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "palace/io/image_file.hpp"
#include "palace/sim/stereo_rig.hpp"
#include "track/contact_sheet.hpp"

namespace palace::tools {
namespace {

namespace fs = std::filesystem;

// Frames faster than this descent rate (fitted over kHeightFitFrames) get a scale prediction.
constexpr double kDescentRateMps = 0.2;
constexpr std::size_t kHeightFitFrames = 5;

struct SequenceInputs {
  std::vector<FrameRow> rows;
  sim::StereoRig rig;
  mpe::MpeGeometry geometry;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_body_from_camera = Eigen::Matrix3d::Identity();
};

Expected<double> CameraPitchOf(const fs::path& dir) {
  const fs::path path = dir / "sequence.json";
  std::ifstream in(path);
  if (!in) return MakeError(ErrorCode::kNotFound, path.string() + ": cannot open");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object())
    return MakeError(ErrorCode::kParseError, path.string() + ": not a readable JSON object");
  const auto it = j.find("camera_pitch_deg");
  if (it == j.end() || !it->is_number() || !(std::abs(it->get<double>()) <= 90))
    return MakeError(
        ErrorCode::kParseError,
        path.string() + ": no camera_pitch_deg in [-90, 90] (palace_render writes it)");
  return DegToRad(it->get<double>());
}

Expected<SequenceInputs> LoadInputs(const fs::path& dir) {
  if (!fs::is_directory(dir))
    return MakeError(ErrorCode::kNotFound, dir.string() + ": not a folder");
  SequenceInputs in;
  auto rows = ReadFramesCsv((dir / "frames.csv").string());
  if (!rows) return rows.error();
  in.rows = std::move(*rows);
  auto pitch = CameraPitchOf(dir);
  if (!pitch) return pitch.error();
  auto rig =
      sim::ReadStereoRig((dir / "left.cahvor").string(), (dir / "right.cahvor").string(), *pitch);
  if (!rig) return rig.error();
  in.rig = *rig;
  const RigidTransform T_body_from_rig = sim::TBodyFromRig(in.rig);
  auto geometry = mpe::MpeGeometry::Create(in.rig.left, T_body_from_rig);
  if (!geometry) return geometry.error().WithContext((dir / "left.cahvor").string());
  in.geometry = *geometry;
  // The tracker's rotation prediction K R K⁻¹: the left model's pinhole linearisation.
  auto intrinsics = in.rig.left.ToIntrinsics();
  if (!intrinsics) return intrinsics.error().WithContext((dir / "left.cahvor").string());
  const auto& [k, T_rig_from_camera] = *intrinsics;
  in.K << k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1;
  in.R_body_from_camera = T_body_from_rig.R * T_rig_from_camera.R;
  return in;
}

double MedianSpacingS(const std::vector<FrameRow>& rows) {
  if (rows.size() < 2) return 0.1;
  std::vector<double> d;
  for (std::size_t i = 1; i < rows.size(); ++i)
    d.push_back(rows[i].t_s - rows[i - 1].t_s);
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

std::string LeftImageName(int frame) {
  char name[48];
  std::snprintf(name, sizeof(name), "frames/%06d_left.png", frame);
  return name;
}

struct AttitudeSample {
  TimeUs t_us = 0;
  EulerAngles attitude;
};

// The AHRS stream: the frames' attitudes (the renderer's poses, the only truth there is) and,
// between frames, their slerp at rate_hz, so that a delay is felt to 1 / rate_hz, not to a
// frame period. rate_hz 0: the frames' samples alone.
std::vector<AttitudeSample> AttitudeStream(const std::vector<FrameRow>& rows, double rate_hz) {
  std::vector<AttitudeSample> stream;
  const TimeUs step_us = rate_hz > 0 ? SecondsToUs(1 / rate_hz) : 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TimeUs t0_us = SecondsToUs(rows[i].t_s);
    stream.push_back({t0_us, rows[i].attitude});
    if (i + 1 == rows.size() || step_us <= 0) continue;
    const TimeUs t1_us = SecondsToUs(rows[i + 1].t_s);
    for (TimeUs t_us = t0_us + step_us; t_us < t1_us - step_us / 4; t_us += step_us) {
      const double f = static_cast<double>(t_us - t0_us) / static_cast<double>(t1_us - t0_us);
      stream.push_back(
          {t_us, mpe::AttitudeTraits::Interpolate(rows[i].attitude, rows[i + 1].attitude, f)});
    }
  }
  return stream;
}

void AddFlag(std::string* flags, const char* flag) {
  if (!flags->empty()) *flags += ';';
  *flags += flag;
}

// The run's state between events.
class SequenceRunner {
 public:
  SequenceRunner(const SequenceRunOptions& options, SequenceInputs inputs,
                 mpe::MonocularEstimator estimator, track::FeatureTracker tracker)
      : m_options(options),
        m_in(std::move(inputs)),
        m_estimator(std::move(estimator)),
        m_tracker(std::move(tracker)) {}

  Expected<SequenceRun> Run() {
    const auto& rows = m_in.rows;
    const std::size_t n = rows.size();
    const std::vector<AttitudeSample> stream = AttitudeStream(rows, m_options.attitude_rate_hz);
    m_run.attitude_samples = static_cast<int>(stream.size());
    m_every = m_options.sheet_every > 0 ? m_options.sheet_every
                                        : std::max(1, static_cast<int>((n + 19) / 20));
    const TimeUs delay_us = SecondsToUs(m_options.attitude_delay_s);
    std::size_t next_attitude = 0;
    auto deliver_until = [&](TimeUs t_us) -> Status {
      while (next_attitude < stream.size() && stream[next_attitude].t_us <= t_us - delay_us) {
        const AttitudeSample& a = stream[next_attitude++];
        m_estimator.AddAttitude(a.t_us, a.attitude);
        m_newest_attitude = a;
        PALACE_RETURN_IF_ERROR(ProcessReady(a.t_us + delay_us));
      }
      return Status::Ok();
    };
    for (std::size_t i = 0; i < n; ++i) {
      const TimeUs t_us = SecondsToUs(rows[i].t_s);
      PALACE_RETURN_IF_ERROR(deliver_until(t_us));
      Pending p{
          i,
          {},
          m_estimator.AddRange(t_us, rows[i].laser_measured_m) == mpe::SampleInsert::kInvalid};
      if (!m_options.true_pixel || static_cast<int>(i) % m_every == 0 || i + 1 == n) {
        auto grey = ReadFrame(i);
        if (!grey) return grey.error();
        p.grey = std::move(*grey);
      }
      m_pending.push_back(std::move(p));
      PALACE_RETURN_IF_ERROR(ProcessReady(t_us));
      if (m_options.progress && n >= 100 && (i + 1) % 25 == 0)
        std::fprintf(stderr, "\rpalace_track: frame %zu/%zu", i + 1, n);
    }
    PALACE_RETURN_IF_ERROR(deliver_until(std::numeric_limits<TimeUs>::max() / 2));
    if (m_options.progress && n >= 100) std::fprintf(stderr, "\n");
    if (m_run.landing_point_frame < 0)
      return MakeError(ErrorCode::kNotFound,
                       (m_options.dir / "frames.csv").string() +
                           ": no frame could place the landing point (first frame's status: " +
                           (m_run.frames.empty() ? "none" : m_run.frames.front().status) + ")");
    m_run.contact_sheet = m_sheet.Compose();
    return std::move(m_run);
  }

 private:
  struct Pending {
    std::size_t index = 0;
    cv::Mat grey;
    bool laser_rejected = false;
  };

  Expected<cv::Mat> ReadFrame(std::size_t i) {
    const std::string name = LeftImageName(m_in.rows[i].frame);
    auto grey = io::ReadImage((m_options.dir / name).string(), io::ImageColour::kGrey);
    if (!grey) return grey.error();
    const camera::ImageSize size = m_in.rig.left.size();
    if (grey->cols != size.width_px || grey->rows != size.height_px)
      return MakeError(ErrorCode::kInvalidArgument,
                       (m_options.dir / name).string() + ": " + std::to_string(grey->cols) + "x" +
                           std::to_string(grey->rows) + ", but left.cahvor is " +
                           std::to_string(size.width_px) + "x" + std::to_string(size.height_px));
    return grey;
  }

  // Frames whose attitude has arrived (synchronised), or all (not), in order.
  Status ProcessReady(TimeUs now_us) {
    while (!m_pending.empty()) {
      const Pending& p = m_pending.front();
      if (m_options.synchronise &&
          (!m_newest_attitude || m_newest_attitude->t_us < SecondsToUs(m_in.rows[p.index].t_s)))
        break;
      PALACE_RETURN_IF_ERROR(Process(p, now_us));
      m_pending.pop_front();
    }
    return Status::Ok();
  }

  Eigen::Matrix3d RCameraFromInertial(const EulerAngles& a) const {
    return m_in.R_body_from_camera.transpose() * RInertialFromBody(a).transpose();
  }

  // The feature's apparent scale since the previous frame: the ratio of the fitted heights when
  // descending (laser noise alone would random-walk the template's scale at hover).
  double PredictedScale(double t_prev_s, double t_s) const {
    if (m_heights.size() < 3) return 1;
    double mt = 0, mh = 0;
    for (const auto& [t, h] : m_heights) {
      mt += t;
      mh += h;
    }
    const double count = static_cast<double>(m_heights.size());
    mt /= count;
    mh /= count;
    double stt = 0, sth = 0;
    for (const auto& [t, h] : m_heights) {
      stt += (t - mt) * (t - mt);
      sth += (t - mt) * (h - mh);
    }
    if (!(stt > 0)) return 1;
    const double rate = sth / stt;
    if (rate > -kDescentRateMps) return 1;
    const double h_prev = mh + rate * (t_prev_s - mt), h_now = mh + rate * (t_s - mt);
    if (!(h_prev > 0) || !(h_now > 0)) return 1;
    return std::clamp(h_prev / h_now, 0.5, 2.0);
  }

  Status Track(const Pending& p, const std::optional<EulerAngles>& attitude, SequenceFrame* f) {
    const FrameRow& row = f->row;
    if (m_options.true_pixel) {
      f->state = "truth";
      f->has_pixel = row.has_true_pixel();
      f->pixel = row.track_true_px;
      f->coherence = 1;
      return Status::Ok();
    }
    if (attitude && std::isfinite(row.laser_measured_m) && !p.laser_rejected) {
      const mpe::HeightSolution h = mpe::HeightAboveLaserSpot(
          m_in.geometry, m_estimator.options().limits, row.laser_measured_m, *attitude);
      if (h.status == mpe::MpeStatus::kOk) {
        m_heights.emplace_back(row.t_s, h.height_m);
        if (m_heights.size() > kHeightFitFrames) m_heights.pop_front();
      }
    }
    if (!m_initialised) {
      if (!row.has_true_pixel())
        return MakeError(ErrorCode::kNotFound,
                         (m_options.dir / "frames.csv").string() + ": frame " +
                             std::to_string(row.frame) +
                             " has no visible track_u, track_v to start tracking from "
                             "(palace_render --track-point)");
      const Eigen::Vector2d start(std::round(row.track_true_px.x()),
                                  std::round(row.track_true_px.y()));
      if (Status st = m_tracker.Initialize(p.grey, start); !st)
        return st.error().WithContext((m_options.dir / f->file).string());
      m_initialised = true;
      f->state = "initial";
      f->has_pixel = true;
      f->pixel = m_tracker.initial_px();
      f->coherence = 1;
    } else {
      track::TrackPrediction prediction;
      if (attitude && m_previous_attitude) {
        prediction.R_cur_from_prev =
            RCameraFromInertial(*attitude) * RCameraFromInertial(*m_previous_attitude).transpose();
        prediction.K = m_in.K;
      }
      prediction.scale = PredictedScale(m_previous_t_s, row.t_s);
      const auto t0 = std::chrono::steady_clock::now();
      auto r = m_tracker.Update(p.grey, &prediction);
      f->track_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      f->timed = true;
      if (!r) return r.error().WithContext((m_options.dir / f->file).string());
      f->state = track::ToString(r->state);
      f->has_pixel = r->state != track::TrackState::kLost;
      f->pixel = r->pixel;
      f->coherence = r->coherence;
      if (r->state == track::TrackState::kCoasting) AddFlag(&f->flag, "coasting");
      if (r->state == track::TrackState::kReacquired) AddFlag(&f->flag, "reacquired");
    }
    m_previous_attitude = attitude;
    m_previous_t_s = row.t_s;
    return Status::Ok();
  }

  Status Process(const Pending& p, TimeUs now_us) {
    SequenceFrame f;
    f.row = m_in.rows[p.index];
    f.file = LeftImageName(f.row.frame);
    if (p.laser_rejected) AddFlag(&f.flag, "laser_rejected");
    std::optional<EulerAngles> attitude;
    if (m_options.synchronise)
      attitude = f.row.attitude;
    else if (m_newest_attitude)
      attitude = m_newest_attitude->attitude;
    PALACE_RETURN_IF_ERROR(Track(p, attitude, &f));

    const TimeUs t_us = SecondsToUs(f.row.t_s);
    if (!f.has_pixel) {
      f.status = "feature lost";
    } else if (!m_estimator.has_landing_point()) {
      if (!f.row.has_true_position())
        return MakeError(ErrorCode::kNotFound,
                         (m_options.dir / "frames.csv").string() + ": frame " +
                             std::to_string(f.row.frame) +
                             " has no true position (north_m, east_m, down_m) to place the "
                             "landing point from");
      f.estimate = m_estimator.InitialiseLandingPoint(t_us, f.pixel, f.row.p_true_ned_m, now_us);
      if (f.estimate.valid) m_run.landing_point_frame = f.row.frame;
      f.status = f.estimate.valid
                     ? "ok"
                     : std::string("no landing point: ") + mpe::ToString(f.estimate.status);
    } else {
      f.estimate = m_estimator.Estimate(t_us, f.pixel, now_us);
      f.status = f.estimate.valid ? "ok" : mpe::ToString(f.estimate.status);
    }
    if (!p.grey.empty() && (m_run.frames.size() % static_cast<std::size_t>(m_every) == 0 ||
                            p.index + 1 == m_in.rows.size())) {
      SheetMark mark;
      mark.has_pixel = f.has_pixel;
      mark.pixel = f.pixel;
      mark.has_true_pixel = f.row.has_true_pixel();
      mark.true_pixel = f.row.track_true_px;
      char label[96];
      std::snprintf(label, sizeof(label), "frame %d  t %.1f s  %s", f.row.frame, f.row.t_s,
                    f.state.c_str());
      mark.label = label;
      mark.warn = !f.estimate.valid ||
                  (f.state != "tracking" && f.state != "initial" && f.state != "truth");
      m_sheet.Add(p.grey, mark);
    }
    m_run.frames.push_back(std::move(f));
    return Status::Ok();
  }

  const SequenceRunOptions& m_options;
  SequenceInputs m_in;
  mpe::MonocularEstimator m_estimator;
  track::FeatureTracker m_tracker;
  std::deque<Pending> m_pending;
  std::optional<AttitudeSample> m_newest_attitude;  // the newest that has arrived
  bool m_initialised = false;
  std::optional<EulerAngles> m_previous_attitude;
  double m_previous_t_s = 0;
  std::deque<std::pair<double, double>> m_heights;  // (t_s, height_m) of the last frames
  int m_every = 1;
  ContactSheet m_sheet;
  SequenceRun m_run;
};

}  // namespace

Expected<SequenceRun> RunSequence(const SequenceRunOptions& options) {
  auto inputs = LoadInputs(options.dir);
  if (!inputs) return inputs.error();
  const double frame_period_s = MedianSpacingS(inputs->rows);
  const double period_s = options.attitude_rate_hz > 0
                              ? std::min(frame_period_s, 1 / options.attitude_rate_hz)
                              : frame_period_s;
  mpe::MonocularEstimatorOptions mo;
  mo.synchronise = options.synchronise;
  // One attitude per frame stands in for the AHRS stream: interpolation may span one spacing
  // (with margin), the laser may miss one return.
  mo.attitude_history.max_gap_us =
      std::max(mo.attitude_history.max_gap_us, SecondsToUs(1.5 * period_s));
  mo.range_history.max_gap_us =
      std::max(mo.range_history.max_gap_us, SecondsToUs(2.5 * frame_period_s));
  mo.attitude_history.window_us =
      std::max(mo.attitude_history.window_us, SecondsToUs(options.attitude_delay_s + 1));
  mo.range_history.window_us =
      std::max(mo.range_history.window_us, SecondsToUs(options.attitude_delay_s + 1));
  const int needed = static_cast<int>(std::ceil((options.attitude_delay_s + 1) / period_s)) + 8;
  mo.attitude_history.capacity = std::max(mo.attitude_history.capacity, needed);
  mo.range_history.capacity = std::max(mo.range_history.capacity, needed);
  auto estimator = mpe::MonocularEstimator::Create(inputs->geometry, mo);
  if (!estimator) return estimator.error();
  track::TrackerOptions to = options.tracker;
  to.max_selection_distance_px = 0;  // track the true point itself, so truth measures drift
  auto tracker = track::FeatureTracker::Create(to);
  if (!tracker) return tracker.error();
  SequenceRunner runner(options, std::move(*inputs), std::move(*estimator), std::move(*tracker));
  return runner.Run();
}

}  // namespace palace::tools
