#include "mission_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "palace/sim/rangefinder.hpp"

namespace palace::tools {
namespace {

using json = nlohmann::json;
constexpr double kNaNClearance = std::numeric_limits<double>::quiet_NaN();

json Vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// One panel of a time series: x = time, y = value, with its axes and title.
void PlotSeries(cv::Mat* canvas, const cv::Rect& box, const std::vector<cv::Point2d>& points,
                const std::string& title, double y_max) {
  cv::rectangle(*canvas, box, cv::Scalar(90, 90, 90), 1);
  cv::putText(*canvas, title, box.tl() + cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  if (points.size() < 2) return;
  double t0 = points.front().x, t1 = points.back().x;
  if (!(t1 > t0)) t1 = t0 + 1;
  auto at = [&](const cv::Point2d& p) {
    const double fx = (p.x - t0) / (t1 - t0), fy = std::clamp(p.y / y_max, 0.0, 1.0);
    return cv::Point(box.x + 30 + static_cast<int>(fx * (box.width - 40)),
                     box.y + box.height - 18 - static_cast<int>(fy * (box.height - 40)));
  };
  for (std::size_t i = 1; i < points.size(); ++i)
    cv::line(*canvas, at(points[i - 1]), at(points[i]), cv::Scalar(160, 60, 20), 1, cv::LINE_AA);
  char label[64];
  std::snprintf(label, sizeof label, "%.1f", y_max);
  cv::putText(*canvas, label, cv::Point(box.x + 2, box.y + 26), cv::FONT_HERSHEY_SIMPLEX, 0.35,
              cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  std::snprintf(label, sizeof label, "%.0f s .. %.0f s", t0, t1);
  cv::putText(*canvas, label, cv::Point(box.x + 30, box.y + box.height - 4),
              cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
}

// The lot's elevation from above (ray casts straight down), `side_m` square around `centre`.
cv::Mat ElevationMap(const sim::World& world, const Eigen::Vector2d& centre, double side_m,
                     int side_px) {
  const sim::WorldRayCaster caster(world);
  cv::Mat map(side_px, side_px, CV_8UC3);
  const double cell = side_m / side_px;
  for (int r = 0; r < side_px; ++r)
    for (int c = 0; c < side_px; ++c) {
      // Rows run south, columns east.
      const Eigen::Vector3d origin(centre.x() + 0.5 * side_m - (r + 0.5) * cell,
                                   centre.y() - 0.5 * side_m + (c + 0.5) * cell, -100.0);
      const auto range = caster.Cast(origin, Eigen::Vector3d(0, 0, 1));
      const double height = range ? 100.0 - *range : 0.0;
      const auto v = static_cast<unsigned char>(std::clamp(70.0 + 90.0 * height, 0.0, 255.0));
      map.at<cv::Vec3b>(r, c) = cv::Vec3b(v, v, v);
    }
  return map;
}

}  // namespace

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  const double last = static_cast<double>(v.size() - 1);
  const auto k = static_cast<std::size_t>(std::min(last, q * last + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

EstimateErrorStats SummariseEstimateErrors(const std::vector<sim_mission::EstimateError>& errors) {
  EstimateErrorStats s;
  if (errors.empty()) return s;
  double sum2 = 0;
  for (const auto& e : errors) {
    sum2 += e.horizontal_m * e.horizontal_m;
    s.horizontal_max_m = std::max(s.horizontal_max_m, e.horizontal_m);
    s.drift_max_m = std::max(s.drift_max_m, std::hypot(e.north_m - errors.front().north_m,
                                                       e.east_m - errors.front().east_m));
  }
  s.count = errors.size();
  s.horizontal_rms_m = std::sqrt(sum2 / static_cast<double>(s.count));
  return s;
}

json MissionReportJson(const sim_mission::MissionRunResult& r, const mission::MissionPlan& plan) {
  json j;
  j["landed"] = r.landed;
  j["aborted"] = r.aborted;
  j["timed_out"] = r.timed_out;
  j["failure"] = r.failure;
  j["end_s"] = r.end_s;
  j["nominal_landing_ne_m"] = {plan.nominal_landing_ne_m().x(), plan.nominal_landing_ne_m().y()};
  if (r.landed) {
    j["touchdown"] = {
        {"p_inertial_m", Vec(r.touchdown_p_inertial_m)},
        {"vertical_speed_mps", r.touchdown_speed_mps},
        {"hazard", r.touchdown_hazard},
        {"clearance_m", r.touchdown_clearance_m ? json(*r.touchdown_clearance_m) : json(nullptr)}};
  }
  if (r.site_inertial_m) j["site_inertial_m"] = Vec(*r.site_inertial_m);
  if (r.site_true_inertial_m) j["site_true_inertial_m"] = Vec(*r.site_true_inertial_m);
  if (std::isfinite(r.touchdown_error_m)) j["touchdown_error_m"] = r.touchdown_error_m;
  json phases = json::array();
  for (const auto& [t, name] : r.phases)
    phases.push_back({{"t_s", t}, {"phase", name}});
  j["phases"] = phases;
  json events = json::array();
  for (const auto& [t, line] : r.events)
    events.push_back({{"t_s", t}, {"text", line}});
  j["events"] = events;
  json decisions = json::array();
  for (const mission::SiteAnswer& a : r.slad_decisions)
    decisions.push_back({{"t_s", UsToSeconds(a.exposure_t_us)},
                         {"found", a.site.found},
                         {"descend", a.descend},
                         {"reason", a.site.reason},
                         {"site_inertial_m", Vec(a.site_inertial_m)},
                         {"stereo_density", a.stereo_density},
                         {"compute_ms", a.compute_ms}});
  j["slad_decisions"] = decisions;
  const EstimateErrorStats e = SummariseEstimateErrors(r.estimate_errors);
  j["mpe"] = {{"estimates", e.count},
              {"horizontal_rms_m", e.horizontal_rms_m},
              {"horizontal_max_m", e.horizontal_max_m},
              {"drift_max_m", e.drift_max_m}};
  // Every estimate against the truth at its exposure, for plots and post-mortems.
  json series = json::array();
  for (const sim_mission::EstimateError& x : r.estimate_errors)
    series.push_back({{"t_s", x.t_s},
                      {"height_m", x.height_m},
                      {"north_m", x.north_m},
                      {"east_m", x.east_m},
                      {"down_m", x.down_m}});
  j["mpe"]["series"] = series;
  j["cycle"] = {{"cycles", r.timing.cycles},
                {"missed_deadlines", r.timing.missed_deadlines},
                {"p50_ms", Percentile(r.timing.cycle_ms, 0.5)},
                {"p99_ms", Percentile(r.timing.cycle_ms, 0.99)},
                {"max_ms", r.timing.max_ms}};
  j["vehicle_rejections"] = r.vehicle_rejections;
  return j;
}

Status WriteMissionReportPng(const std::filesystem::path& path, const sim::World& world,
                             const sim_mission::MissionRunResult& r,
                             const mission::MissionPlan& plan) {
  constexpr int kMapPx = 480;
  const Eigen::Vector2d centre = r.site_inertial_m ? Eigen::Vector2d(r.site_inertial_m->head<2>())
                                                   : plan.nominal_landing_ne_m();
  double side_m = 40;
  for (const Eigen::Vector4d& p : r.track)
    side_m =
        std::max(side_m, 2.2 * std::max(std::abs(p[1] - centre.x()), std::abs(p[2] - centre.y())));
  side_m = std::min(side_m, 200.0);
  cv::Mat canvas(kMapPx + 280, kMapPx + 900, CV_8UC3, cv::Scalar(250, 250, 250));
  cv::Mat map = ElevationMap(world, centre, side_m, kMapPx);
  auto px = [&](const Eigen::Vector2d& ne) {
    return cv::Point(static_cast<int>((ne.y() - centre.y() + 0.5 * side_m) / side_m * kMapPx),
                     static_cast<int>((centre.x() + 0.5 * side_m - ne.x()) / side_m * kMapPx));
  };
  for (std::size_t i = 1; i < r.track.size(); ++i)
    cv::line(map, px({r.track[i - 1][1], r.track[i - 1][2]}), px({r.track[i][1], r.track[i][2]}),
             cv::Scalar(200, 120, 0), 1, cv::LINE_AA);
  cv::drawMarker(map, px(plan.nominal_landing_ne_m()), cv::Scalar(0, 160, 255), cv::MARKER_DIAMOND,
                 12, 2);
  if (r.site_true_inertial_m)
    cv::drawMarker(map, px(r.site_true_inertial_m->head<2>()), cv::Scalar(0, 170, 0),
                   cv::MARKER_CROSS, 16, 2);
  if (r.landed)
    cv::circle(map, px(r.touchdown_p_inertial_m.head<2>()), 6,
               r.touchdown_hazard ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 120, 0), 2, cv::LINE_AA);
  map.copyTo(canvas(cv::Rect(10, 30, kMapPx, kMapPx)));
  char title[200];
  std::snprintf(title, sizeof title,
                "%s   touchdown %.2f m from the site, %.1f m clear of hazards   %.0f m square",
                r.landed ? (r.touchdown_hazard ? "LANDED ON A HAZARD" : "landed safely")
                         : (r.aborted ? "aborted" : "no touchdown"),
                r.touchdown_error_m, r.touchdown_clearance_m.value_or(kNaNClearance), side_m);
  cv::putText(canvas, title, cv::Point(10, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  // SLAD's pictures, up to four, each with its answer and its safe-landing map (Fig. 2.7).
  int slot = 0;
  for (const mission::SiteAnswer& a : r.slad_decisions) {
    if (slot == 4 || a.left.empty()) break;
    cv::Mat colour;
    cv::cvtColor(a.left, colour, cv::COLOR_GRAY2BGR);
    cv::resize(colour, colour, cv::Size(240, 180));
    const double sx = 240.0 / a.left.cols, sy = 180.0 / a.left.rows;
    if (a.site.found)
      cv::drawMarker(colour,
                     cv::Point(static_cast<int>(a.site_left_px.x() * sx),
                               static_cast<int>(a.site_left_px.y() * sy)),
                     cv::Scalar(0, 200, 0), cv::MARKER_CROSS, 18, 2);
    const cv::Rect box(kMapPx + 20 + (slot % 2) * 440, 30 + (slot / 2) * 215, 240, 180);
    colour.copyTo(canvas(box));
    if (!a.safe_landing_map.empty()) {  // SLAD's safe-landing map beside its picture
      cv::Mat map_px;
      cv::resize(a.safe_landing_map, map_px, cv::Size(180, 180), 0, 0, cv::INTER_NEAREST);
      map_px.copyTo(canvas(cv::Rect(box.x + 250, box.y, 180, 180)));
    }
    char caption[96];
    std::snprintf(caption, sizeof caption, "SLAD %.1f s: %s", UsToSeconds(a.exposure_t_us),
                  a.site.found ? "site" : (a.descend ? "descend" : "no site"));
    cv::putText(canvas, caption, cv::Point(box.x, box.y + box.height + 14),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
    ++slot;
  }
  std::vector<cv::Point2d> height, error;
  double h_max = 1, e_max = 0.5;
  for (const Eigen::Vector4d& p : r.track) {
    height.emplace_back(p[0], p[3]);
    h_max = std::max(h_max, p[3]);
  }
  for (const auto& e : r.estimate_errors) {
    error.emplace_back(e.t_s, e.horizontal_m);
    e_max = std::max(e_max, e.horizontal_m);
  }
  PlotSeries(&canvas, cv::Rect(10, kMapPx + 40, (kMapPx + 500) / 2, 230), height,
             "height above ground (m)", h_max);
  PlotSeries(&canvas, cv::Rect(20 + (kMapPx + 500) / 2, kMapPx + 40, (kMapPx + 500) / 2, 230),
             error, "vision estimate - truth, horizontal (m)", e_max);
  try {
    if (!cv::imwrite(path.string(), canvas))
      return MakeError(ErrorCode::kInvalidArgument, path.string() + ": cannot write");
  } catch (const cv::Exception&) {
    return MakeError(ErrorCode::kInvalidArgument, path.string() + ": cannot write");
  }
  return Status::Ok();
}

}  // namespace palace::tools
