#include "track/frames_csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "cli_args.hpp"

namespace palace::tools {
namespace {

Unexpected CsvError(const std::string& path, int line, const std::string& what) {
  return MakeError(ErrorCode::kParseError, path + ": line " + std::to_string(line) + ": " + what);
}

// "" → NaN (an absent value); otherwise the whole field must be a number (nan, inf allowed:
// the caller judges them).
bool ParseField(const std::string& field, double* value) {
  if (field.empty()) {
    *value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(field.c_str(), &end);
  return end != field.c_str() && *end == '\0';
}

}  // namespace

Expected<std::vector<FrameRow>> ReadFramesCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) return MakeError(ErrorCode::kNotFound, path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) return MakeError(ErrorCode::kParseError, path + ": empty");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::map<std::string, std::size_t> column;
  const std::vector<std::string> header = SplitList(line);
  for (std::size_t i = 0; i < header.size(); ++i)
    column[header[i]] = i;
  for (const char* required :
       {"frame", "t_s", "roll_deg", "pitch_deg", "yaw_deg", "laser_measured_m"})
    if (!column.count(required))
      return CsvError(path, 1,
                      std::string("no column '") + required +
                          "' (palace_render --trajectory writes frames.csv)");
  const bool has_position =
      column.count("north_m") && column.count("east_m") && column.count("down_m");
  const bool has_track = column.count("track_u") && column.count("track_v");

  std::vector<FrameRow> rows;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> fields = SplitList(line);
    if (fields.size() != header.size())
      return CsvError(path, line_number,
                      std::to_string(fields.size()) + " fields, the header has " +
                          std::to_string(header.size()));
    auto get = [&](const std::string& name, double* v) -> Status {
      if (!ParseField(fields[column.at(name)], v))
        return CsvError(path, line_number,
                        name + ": '" + fields[column.at(name)] + "' is not a number");
      return Status::Ok();
    };
    auto get_finite = [&](const std::string& name, double* v) -> Status {
      PALACE_RETURN_IF_ERROR(get(name, v));
      if (!std::isfinite(*v))
        return CsvError(path, line_number,
                        name + ": '" + fields[column.at(name)] + "' is not a finite number");
      return Status::Ok();
    };
    FrameRow r;
    double frame = 0, roll = 0, pitch = 0, yaw = 0;
    PALACE_RETURN_IF_ERROR(get_finite("frame", &frame));
    PALACE_RETURN_IF_ERROR(get_finite("t_s", &r.t_s));
    PALACE_RETURN_IF_ERROR(get_finite("roll_deg", &roll));
    PALACE_RETURN_IF_ERROR(get_finite("pitch_deg", &pitch));
    PALACE_RETURN_IF_ERROR(get_finite("yaw_deg", &yaw));
    PALACE_RETURN_IF_ERROR(get("laser_measured_m", &r.laser_measured_m));
    if (frame < 0 || frame > 9'999'999 || frame != std::floor(frame))
      return CsvError(
          path, line_number,
          "frame: '" + fields[column.at("frame")] + "' is not a whole number in [0, 9999999]");
    r.frame = static_cast<int>(frame);
    if (std::abs(r.t_s) > 1e9)
      return CsvError(path, line_number, "t_s = " + fields[column.at("t_s")] + " is beyond 1e9 s");
    if (std::abs(roll) > 360 || std::abs(pitch) > 360 || std::abs(yaw) > 360)
      return CsvError(path, line_number, "roll_deg, pitch_deg, yaw_deg must be within ±360");
    r.attitude = {DegToRad(roll), DegToRad(pitch), DegToRad(yaw)};
    if (has_position) {
      for (int k = 0; k < 3; ++k)
        PALACE_RETURN_IF_ERROR(get(k == 0   ? "north_m"
                                   : k == 1 ? "east_m"
                                            : "down_m",
                                   &r.p_true_ned_m(k)));
    }
    if (has_track) {
      PALACE_RETURN_IF_ERROR(get("track_u", &r.track_true_px.x()));
      PALACE_RETURN_IF_ERROR(get("track_v", &r.track_true_px.y()));
      double visible = 1;
      if (column.count("track_visible")) PALACE_RETURN_IF_ERROR(get("track_visible", &visible));
      r.track_visible = visible == 1;
    }
    if (!rows.empty()) {
      if (!(r.t_s > rows.back().t_s))
        return CsvError(path, line_number,
                        "t_s = " + fields[column.at("t_s")] +
                            " is not after the previous row's: times must increase");
      if (r.frame <= rows.back().frame)
        return CsvError(path, line_number,
                        "frame " + std::to_string(r.frame) + " does not follow frame " +
                            std::to_string(rows.back().frame));
    }
    rows.push_back(r);
  }
  if (rows.empty()) return MakeError(ErrorCode::kParseError, path + ": no frames");
  return rows;
}

}  // namespace palace::tools
