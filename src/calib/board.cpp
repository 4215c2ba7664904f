#include "palace/calib/board.hpp"

#include <charconv>
#include <cmath>
#include <string_view>
#include <system_error>

namespace palace::calib {

namespace {

// Upper bound on features per row or column: far beyond any printable board, but it keeps
// cols * rows well inside int and rejects typos such as "10000x7".
constexpr int kMaxFeaturesPerSide = 1000;

constexpr double kDefaultDotDiameterRatio = BoardSpec{}.dot_diameter_ratio;

std::vector<std::string_view> Split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(separator, start);
    if (end == std::string_view::npos) {
      parts.push_back(text.substr(start));
      return parts;
    }
    parts.push_back(text.substr(start, end - start));
    start = end + 1;
  }
}

// Whole-field parses: trailing characters ("7a", "0.05m") are an error, not ignored.
bool ParseInt(std::string_view field, int& value) {
  if (field.empty()) return false;
  const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  return ec == std::errc() && ptr == field.data() + field.size();
}

bool ParseDouble(std::string_view field, double& value) {
  if (field.empty()) return false;
  const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  return ec == std::errc() && ptr == field.data() + field.size();
}

// Shortest text that reads back to the same double.
std::string FormatDouble(double value) {
  char buffer[64];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (ec != std::errc()) return std::to_string(value);
  return std::string(buffer, ptr);
}

}  // namespace

Expected<BoardSpec> ParseBoardSpec(const std::string& text) {
  const auto fail = [&text](ErrorCode code, const std::string& what) {
    return MakeError(code, "board spec \"" + text + "\": " + what);
  };

  const std::vector<std::string_view> fields = Split(text, ':');
  if (fields.size() < 3 || fields.size() > 4) {
    return fail(ErrorCode::kParseError, "expected TYPE:COLSxROWS:SPACING_M[:DOT_DIAMETER_M], got " +
                                            std::to_string(fields.size()) + " field(s)");
  }

  BoardSpec spec;
  if (fields[0] == "dots") {
    spec.type = BoardType::kDots;
  } else if (fields[0] == "chess") {
    spec.type = BoardType::kChessboard;
  } else {
    return fail(ErrorCode::kParseError, "unknown board type \"" + std::string(fields[0]) +
                                            "\" in field 1 (expected dots or chess)");
  }
  const bool dots = spec.type == BoardType::kDots;

  const std::vector<std::string_view> size = Split(fields[1], 'x');
  if (size.size() != 2 || !ParseInt(size[0], spec.cols) || !ParseInt(size[1], spec.rows)) {
    return fail(ErrorCode::kParseError, "expected COLSxROWS in field 2");
  }
  // A chessboard needs at least 3x3 inner corners for OpenCV's detector; two dots per side
  // already define a grid.
  const int min_side = dots ? 2 : 3;
  if (spec.cols < min_side || spec.rows < min_side) {
    return fail(ErrorCode::kInvalidArgument,
                "COLSxROWS in field 2 must be at least " + std::to_string(min_side) + "x" +
                    std::to_string(min_side) + (dots ? " dots" : " inner corners") + ", got " +
                    std::string(fields[1]));
  }
  if (spec.cols > kMaxFeaturesPerSide || spec.rows > kMaxFeaturesPerSide) {
    return fail(ErrorCode::kInvalidArgument, "COLSxROWS in field 2 must be at most " +
                                                 std::to_string(kMaxFeaturesPerSide) +
                                                 " per side, got " + std::string(fields[1]));
  }

  if (!ParseDouble(fields[2], spec.spacing_m)) {
    return fail(ErrorCode::kParseError, "expected SPACING_M (a number, metres) in field 3, got \"" +
                                            std::string(fields[2]) + "\"");
  }
  if (!std::isfinite(spec.spacing_m) || spec.spacing_m <= 0.0) {
    return fail(ErrorCode::kInvalidArgument,
                "spacing in field 3 must be positive and finite, got " + std::string(fields[2]));
  }

  if (fields.size() == 4) {
    if (!dots) {
      return fail(ErrorCode::kParseError,
                  "field 4 (dot diameter) applies to dots boards only, not to chess");
    }
    double diameter_m = 0.0;
    if (!ParseDouble(fields[3], diameter_m)) {
      return fail(ErrorCode::kParseError,
                  "expected DOT_DIAMETER_M (a number, metres) in field 4, got \"" +
                      std::string(fields[3]) + "\"");
    }
    if (!std::isfinite(diameter_m) || diameter_m <= 0.0) {
      return fail(
          ErrorCode::kInvalidArgument,
          "dot diameter in field 4 must be positive and finite, got " + std::string(fields[3]));
    }
    if (diameter_m >= spec.spacing_m) {
      return fail(ErrorCode::kInvalidArgument,
                  "dot diameter in field 4 (" + std::string(fields[3]) +
                      ") must be smaller than the spacing (" + std::string(fields[2]) + ")");
    }
    spec.dot_diameter_ratio = diameter_m / spec.spacing_m;
  }
  return spec;
}

std::string ToString(const BoardSpec& spec) {
  const bool dots = spec.type == BoardType::kDots;
  // Built by appending: GCC 12 reports a spurious -Wrestrict for chains of operator+ here.
  std::string text = dots ? "dots" : "chess";
  text.append(":").append(std::to_string(spec.cols)).append("x");
  text.append(std::to_string(spec.rows)).append(":").append(FormatDouble(spec.spacing_m));
  // The diameter is written only when it differs from the default, so that the common spec
  // stays in its short form.
  if (dots && spec.dot_diameter_ratio != kDefaultDotDiameterRatio) {
    text.append(":").append(FormatDouble(spec.dot_diameter_ratio * spec.spacing_m));
  }
  return text;
}

std::vector<Eigen::Vector3d> BoardPoints(const BoardSpec& spec) {
  std::vector<Eigen::Vector3d> points;
  if (spec.cols <= 0 || spec.rows <= 0) return points;
  points.reserve(static_cast<std::size_t>(spec.cols) * static_cast<std::size_t>(spec.rows));
  for (int row = 0; row < spec.rows; ++row) {
    for (int col = 0; col < spec.cols; ++col) {
      points.emplace_back(col * spec.spacing_m, row * spec.spacing_m, 0.0);
    }
  }
  return points;
}

}  // namespace palace::calib
