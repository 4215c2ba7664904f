#include "campaign_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace palace::campaign {

using json = nlohmann::json;

namespace {

constexpr int kWidth = 920, kHeight = 560;
constexpr int kLeft = 90, kRight = 700, kTop = 70, kBottom = 470;  // plot area
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kBlack(0, 0, 0), kGridGrey(225, 225, 225), kAxisGrey(90, 90, 90);

// Outcome colours (BGR): success green, false positive red, false negative orange, error grey.
struct Series {
  const char* key;
  const char* label;
  cv::Scalar colour;
};
const Series kSeries[] = {{"success", "success", cv::Scalar(80, 175, 60)},
                          {"false_positive", "false positive", cv::Scalar(60, 60, 215)},
                          {"false_negative", "false negative", cv::Scalar(40, 160, 245)},
                          {"error", "error", cv::Scalar(160, 160, 160)}};

int Px(double v) {
  return static_cast<int>(std::lround(v));
}

// v with the given number of decimals.
std::string Format(int decimals, double v) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, v);
  return text;
}

void Text(cv::Mat* img, const std::string& s, cv::Point at, double scale = 0.5,
          const cv::Scalar& colour = kBlack, int thickness = 1) {
  cv::putText(*img, s, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

// Text centred horizontally on x, baseline at y.
void CentredText(cv::Mat* img, const std::string& s, int x, int y, double scale = 0.5,
                 int thickness = 1, const cv::Scalar& colour = kBlack) {
  int base = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, thickness, &base);
  Text(img, s, cv::Point(x - size.width / 2, y), scale, colour, thickness);
}

// Text turned 90° anticlockwise, centred vertically on y, its left edge at x.
void VerticalText(cv::Mat* img, const std::string& s, int x, int y, double scale = 0.5) {
  int base = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, 1, &base);
  cv::Mat strip(size.height + base + 4, size.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
  Text(&strip, s, cv::Point(2, size.height + 2), scale);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int top = std::clamp(y - turned.rows / 2, 0, img->rows - turned.rows);
  const int left = std::clamp(x, 0, img->cols - turned.cols);
  turned.copyTo((*img)(cv::Rect(left, top, turned.cols, turned.rows)));
}

void DashedLine(cv::Mat* img, cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  const int dashes = std::max(1, static_cast<int>(length / 8.0));
  for (int i = 0; i < dashes; i += 2) {
    const double t0 = static_cast<double>(i) / dashes, t1 = static_cast<double>(i + 1) / dashes;
    cv::line(*img, cv::Point(Px(a.x + t0 * (b.x - a.x)), Px(a.y + t0 * (b.y - a.y))),
             cv::Point(Px(a.x + t1 * (b.x - a.x)), Px(a.y + t1 * (b.y - a.y))), colour, thickness,
             cv::LINE_AA);
  }
}

// A "nice" tick step (1, 2 or 5 × 10^k) giving at most about 6 ticks up to max.
double NiceStep(double max) {
  const double raw = max / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) return m * mag;
  return 10.0 * mag;
}

cv::Mat Canvas(const std::string& title, const std::string& subtitle) {
  cv::Mat img(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  // The title shrinks until it fits the canvas.
  double scale = 0.7;
  int base = 0;
  while (scale > 0.4 && cv::getTextSize(title, kFont, scale, 2, &base).width > kWidth - 30)
    scale -= 0.05;
  CentredText(&img, title, kWidth / 2, 30, scale, 2);
  CentredText(&img, subtitle, kWidth / 2, 54, 0.45, 1, kAxisGrey);
  return img;
}

// Horizontal grid lines and y ticks from 0 to y_max every step; y axis label.
void YAxis(cv::Mat* img, double y_max, double step, int decimals, const std::string& label) {
  for (double v = 0; v <= y_max + 1e-9; v += step) {
    const int y = Px(kBottom - v / y_max * (kBottom - kTop));
    cv::line(*img, cv::Point(kLeft, y), cv::Point(kRight, y), kGridGrey, 1);
    cv::line(*img, cv::Point(kLeft - 5, y), cv::Point(kLeft, y), kAxisGrey, 1);
    const std::string s = Format(decimals, v);
    int base = 0;
    const cv::Size size = cv::getTextSize(s, kFont, 0.45, 1, &base);
    Text(img, s, cv::Point(kLeft - 9 - size.width, y + size.height / 2), 0.45);
  }
  VerticalText(img, label, 12, (kTop + kBottom) / 2, 0.55);
}

void Frame(cv::Mat* img, const std::string& x_label) {
  cv::line(*img, cv::Point(kLeft, kBottom), cv::Point(kRight, kBottom), kAxisGrey, 1);
  cv::line(*img, cv::Point(kLeft, kTop), cv::Point(kLeft, kBottom), kAxisGrey, 1);
  CentredText(img, x_label, (kLeft + kRight) / 2, kBottom + 62, 0.55);
}

void LegendEntry(cv::Mat* img, int row, const cv::Scalar& colour, const std::string& label,
                 bool dashed = false) {
  const int x = kRight + 24, y = kTop + 10 + 28 * row;
  if (dashed)
    DashedLine(img, cv::Point(x, y + 7), cv::Point(x + 18, y + 7), colour, 2);
  else
    cv::rectangle(*img, cv::Rect(x, y, 18, 14), colour, cv::FILLED);
  Text(img, label, cv::Point(x + 26, y + 12), 0.5);
}

std::string Subtitle(const json& summary) {
  const json& c = summary.at("campaign");
  std::string s = std::to_string(c.at("trials_per_condition").get<int>()) +
                  " trials per condition, seed " + std::to_string(c.at("seed").get<long>()) +
                  ", pyramid level " + std::to_string(c.at("pyramid_level").get<int>());
  if (c.at("shard").is_string()) s += ", shard " + c.at("shard").get<std::string>();
  return s;
}

std::string ValueLabel(double v) {
  return Format(v == std::round(v) ? 0 : 2, v);
}

}  // namespace

cv::Mat OutcomeChart(const json& summary, const json& experiment) {
  const std::string name = experiment.at("name").get<std::string>();
  cv::Mat img = Canvas("SLAD outcomes vs " + experiment.at("axis").get<std::string>() +
                           " (cf. thesis Fig. " + experiment.at("figure").get<std::string>() + ")",
                       Subtitle(summary));
  YAxis(&img, 100.0, 20.0, 0, "trials (%)");
  const json& ids = experiment.at("conditions");
  const json& values = experiment.at("values");
  const int n = static_cast<int>(ids.size());
  const double slot = static_cast<double>(kRight - kLeft) / std::max(n, 1);
  const auto centre = [&](int i) { return kLeft + (i + 0.5) * slot; };
  for (int i = 0; i < n; ++i) {
    const json& c =
        summary.at("conditions").at(ids[static_cast<std::size_t>(i)].get<std::string>());
    const int trials = c.at("trials").get<int>();
    const int x0 = Px(centre(i) - 0.3 * slot), x1 = Px(centre(i) + 0.3 * slot);
    if (trials == 0) {
      cv::rectangle(img, cv::Point(x0, kTop), cv::Point(x1, kBottom), kAxisGrey, 1);
      CentredText(&img, "no trials", Px(centre(i)), (kTop + kBottom) / 2, 0.45);
    } else {
      double below = 0;  // % stacked so far
      for (const Series& s : kSeries) {
        const double pct = 100.0 * c.at(s.key).get<int>() / trials;
        if (pct <= 0) continue;
        const int y_low = Px(kBottom - below / 100.0 * (kBottom - kTop));
        const int y_high = Px(kBottom - (below + pct) / 100.0 * (kBottom - kTop));
        cv::rectangle(img, cv::Point(x0, y_high), cv::Point(x1, y_low), s.colour, cv::FILLED);
        if (y_low - y_high >= 18)
          CentredText(&img, Format(0, pct) + "%", Px(centre(i)), (y_low + y_high) / 2 + 6, 0.45, 1,
                      cv::Scalar(255, 255, 255));
        below += pct;
      }
    }
    const double v = values[static_cast<std::size_t>(i)].get<double>();
    cv::line(img, cv::Point(Px(centre(i)), kBottom), cv::Point(Px(centre(i)), kBottom + 5),
             kAxisGrey, 1);
    CentredText(&img, ValueLabel(v), Px(centre(i)), kBottom + 24, 0.55);
    CentredText(&img, "n=" + std::to_string(trials), Px(centre(i)), kBottom + 42, 0.4, 1,
                kAxisGrey);
  }
  Frame(&img, experiment.at("axis").get<std::string>());
  int row = 0;
  for (const Series& s : kSeries)
    LegendEntry(&img, row++, s.colour, s.label);
  if (name == "spacing" && n >= 2) {
    // The lander base: the condition values are evenly spread, so 100 % sits where the
    // value scale puts it between the neighbouring bars.
    const double v0 = values[0].get<double>(),
                 v1 = values[static_cast<std::size_t>(n - 1)].get<double>();
    const double x = centre(0) + (100.0 - v0) / (v1 - v0) * (centre(n - 1) - centre(0));
    DashedLine(&img, cv::Point(Px(x), kTop), cv::Point(Px(x), kBottom), kBlack, 2);
    const std::string label = "100% = lander base";
    int base = 0;
    const cv::Size size = cv::getTextSize(label, kFont, 0.45, 1, &base);
    cv::rectangle(img, cv::Rect(Px(x) + 4, kTop + 2, size.width + 6, size.height + base + 4),
                  cv::Scalar(255, 255, 255), cv::FILLED);
    Text(&img, label, cv::Point(Px(x) + 7, kTop + 4 + size.height), 0.45);
    LegendEntry(&img, row++, kBlack, "lander base", true);
  }
  return img;
}

cv::Mat GridTimeChart(const json& summary, const json& experiment) {
  cv::Mat img = Canvas("SLAD time per frame vs elevation grid size (cf. thesis Fig. 4.19)",
                       Subtitle(summary));
  const json& ids = experiment.at("conditions");
  const json& values = experiment.at("values");
  const std::size_t n = ids.size();
  double y_max = 0;
  for (const json& id : ids) {
    const json& ms = summary.at("conditions").at(id.get<std::string>()).at("slad_ms");
    if (ms.at("max").is_number()) y_max = std::max(y_max, ms.at("max").get<double>());
  }
  if (!(y_max > 0)) y_max = 1.0;
  const double step = NiceStep(y_max);
  y_max = std::ceil(y_max / step) * step;
  YAxis(&img, y_max, step, step >= 1 ? 0 : 2, "SLAD time per frame (ms)");
  const double v0 = values[0].get<double>(), v1 = values[n - 1].get<double>();
  const double span = v1 > v0 ? v1 - v0 : 1.0;
  const auto x_of = [&](double v) { return kLeft + 40 + (v - v0) / span * (kRight - kLeft - 80); };
  const auto y_of = [&](double ms) { return kBottom - ms / y_max * (kBottom - kTop); };
  const cv::Scalar kLine(170, 90, 30);
  std::vector<cv::Point> points;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = values[i].get<double>();
    const int x = Px(x_of(v));
    cv::line(img, cv::Point(x, kBottom), cv::Point(x, kBottom + 5), kAxisGrey, 1);
    CentredText(&img, ValueLabel(v), x, kBottom + 24, 0.55);
    const json& ms = summary.at("conditions").at(ids[i].get<std::string>()).at("slad_ms");
    if (!ms.at("mean").is_number()) continue;
    const int y_lo = Px(y_of(ms.at("min").get<double>())),
              y_hi = Px(y_of(ms.at("max").get<double>()));
    cv::line(img, cv::Point(x, y_lo), cv::Point(x, y_hi), kAxisGrey, 1, cv::LINE_AA);
    cv::line(img, cv::Point(x - 5, y_lo), cv::Point(x + 5, y_lo), kAxisGrey, 1);
    cv::line(img, cv::Point(x - 5, y_hi), cv::Point(x + 5, y_hi), kAxisGrey, 1);
    const double mean = ms.at("mean").get<double>();
    points.emplace_back(x, Px(y_of(mean)));
    Text(&img, Format(0, mean), cv::Point(x + 8, Px(y_of(mean)) - 8), 0.42);
  }
  for (std::size_t i = 1; i < points.size(); ++i)
    cv::line(img, points[i - 1], points[i], kLine, 2, cv::LINE_AA);
  for (const cv::Point& p : points)
    cv::circle(img, p, 5, kLine, cv::FILLED, cv::LINE_AA);
  Frame(&img, experiment.at("axis").get<std::string>());
  LegendEntry(&img, 0, kLine, "mean");
  LegendEntry(&img, 1, kAxisGrey, "min - max");
  return img;
}

Status WriteCharts(const std::filesystem::path& dir, const json& summary) {
  for (const json& e : summary.at("experiments")) {
    const std::string name = e.at("name").get<std::string>();
    const auto write = [&dir](const std::string& file, const cv::Mat& img) -> Status {
      const std::string path = (dir / file).string();
      if (!cv::imwrite(path, img)) return MakeError(ErrorCode::kIoError, path + ": cannot write");
      return Status::Ok();
    };
    PALACE_RETURN_IF_ERROR(write("slad_" + name + ".png", OutcomeChart(summary, e)));
    if (name == "grid")
      PALACE_RETURN_IF_ERROR(write("slad_grid_time.png", GridTimeChart(summary, e)));
  }
  return Status::Ok();
}

}  // namespace palace::campaign
