// palace_calib_compare: palace's stereo calibration against OpenCV's on the same images.
//
// One run calibrates the same chessboard stereo pairs three ways and prints a table:
//   palace                   DetectBoard + CalibrateStereo with default options, exactly as
//                            palace_calibrate does;
//   OpenCV (own corners)     findChessboardCorners + cornerSubPix (as OpenCV's
//                            stereo_calib.cpp), calibrateCamera per camera, then a joint
//                            stereoCalibrate of both cameras' intrinsics and the extrinsics;
//   OpenCV (palace corners)  the same OpenCV solver on palace's corner positions, so that the
//                            solvers are compared on identical observations.
// OpenCV's model is k1, k2 with p1 = p2 = k3 = 0: x_d = x_u (1 + k1 r² + k2 r⁴), the same
// family as palace's CAHVOR with r0 = 0 and O = A. Every RMS in the table is palace's
// definition, sqrt(mean over both cameras' observations of |residual|²); for OpenCV it is
// recomputed here with projectPoints, next to the value stereoCalibrate returned.

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "build_info.hpp"
#include "cli.hpp"
#include "cli_args.hpp"
#include "palace/calib/board.hpp"
#include "palace/calib/board_detector.hpp"
#include "palace/calib/image_set.hpp"
#include "palace/calib/stereo_calibration.hpp"
#include "palace/core/time.hpp"
#include "solver_logging.hpp"

namespace {

using namespace palace;
using tools::Fail;
using Clock = std::chrono::steady_clock;
using Json = nlohmann::json;

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();
constexpr double kDefaultPublishedLeftFx = 535.9157;  // left_intrinsics.yml, OpenCV samples
constexpr double kMaxRmsRatio = 1.1;
constexpr double kMaxFxRelError = 0.01;
constexpr double kMaxBaselineDiffMm = 2.0;
// OpenCV's returned RMS "matches" the recomputed one when they agree to this fraction.
constexpr double kRmsMatchRelTolerance = 1e-3;

constexpr const char* kUsage =
    R"(usage: palace_calib_compare --board chess:COLSxROWS:SQUARE_M --left GLOB --right GLOB [options]

Calibrates one set of chessboard stereo pairs with palace and with OpenCV in the same run
and compares the results:
  palace                   DetectBoard + CalibrateStereo (default options), as palace_calibrate
  OpenCV (own corners)     findChessboardCorners + cornerSubPix(11x11), calibrateCamera per
                           camera, then stereoCalibrate refining both cameras' intrinsics and
                           the extrinsics; model k1, k2 (p1 = p2 = k3 = 0), the radial-only
                           family of palace's CAHVOR with O = A
  OpenCV (palace corners)  the same OpenCV solver on palace's detections
Every rms_px is sqrt(mean over both cameras' observations of |residual|^2), palace's
definition; OpenCV's is recomputed with projectPoints and shown next to its returned value.

required:
  --board SPEC               chess:COLSxROWS:SQUARE_M (inner corners), e.g. chess:9x6:0.025
  --left GLOB                left images (quote the glob)
  --right GLOB               right images; paired with the left ones in sorted order

options:
  --json FILE                write every number as JSON to FILE
  --published-left-fx PX     published left focal length to compare with (default 535.9157,
                             OpenCV's left_intrinsics.yml for its left01..14.jpg samples)
  --check                    exit 1 unless every target holds: palace rms <= 1.1 x OpenCV's
                             (own corners), palace left fx within 1 % of the published one,
                             palace baseline within 2 mm of OpenCV's (own corners)
  -q, --quiet                no progress on stderr
  -h, --help                 this text
  --version                  the sources it was built from

exit status: 0 done (and, with --check, every target holds), 1 bad input, calibration
failure or a failed target, 2 bad command line.
)";

// One camera's fitted intrinsics: focal lengths, principal point and the two radial terms
// (r1, r2 of CAHVOR for palace, k1, k2 for OpenCV).
struct CameraFit {
  double fx_px = kNoValue, fy_px = kNoValue, cx_px = kNoValue, cy_px = kNoValue;
  double radial1 = kNoValue, radial2 = kNoValue;
  double rms_px = kNoValue;
  int observations = 0;
};

struct MethodResult {
  std::string name;
  CameraFit left, right;
  double rms_px = kNoValue;           // palace's definition, both cameras
  double returned_rms_px = kNoValue;  // OpenCV: what stereoCalibrate returned
  double baseline_mm = kNoValue;
  double rotation_deg = kNoValue;  // angle of the rotation between the cameras
  double detect_ms = kNoValue;
  double solve_ms = kNoValue;
  int stereo_views = 0;
  // palace only
  int outliers_dropped = 0;
  double rms_all_observations_px = kNoValue;  // outliers included
};

// Per view, one camera's corners (nothing where the board was not found).
using CornerSets = std::vector<std::optional<std::vector<cv::Point2f>>>;

// The left camera's pose of one view that minimises both cameras' reprojection error for
// fixed intrinsics and extrinsics (stereoCalibrate optimises these poses but does not return
// them): solvePnP on the left image, then Levenberg-Marquardt over the 6 pose parameters
// with projectPoints' and composeRT's Jacobians. Returns the squared residual sums of the
// left and right images at the refined pose.
std::pair<double, double> StereoViewResiduals(const std::vector<cv::Point3d>& object,
                                              const std::vector<cv::Point2f>& left_px,
                                              const std::vector<cv::Point2f>& right_px,
                                              const cv::Mat& K1, const cv::Mat& D1,
                                              const cv::Mat& K2, const cv::Mat& D2,
                                              const cv::Mat& om, const cv::Mat& T) {
  const int n = static_cast<int>(object.size());
  std::vector<cv::Point3f> object_f;
  for (const auto& p : object) {
    object_f.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y),
                          static_cast<float>(p.z));
  }
  cv::Mat rvec, tvec;
  cv::solvePnP(object_f, left_px, K1, D1, rvec, tvec);
  rvec.convertTo(rvec, CV_64F);
  tvec.convertTo(tvec, CV_64F);

  // Residuals (4n: left x, y per point, then right) and, if J, their Jacobian (4n x 6).
  auto evaluate = [&](const cv::Mat& r, const cv::Mat& t, cv::Mat* residual, cv::Mat* J,
                      double* left_sq, double* right_sq) {
    std::vector<cv::Point2d> projected_left, projected_right;
    cv::Mat jac_left, jac_right;
    cv::projectPoints(object, r, t, K1, D1, projected_left, jac_left);
    cv::Mat r3, t3, dr3dr1, dr3dt1, dr3dr2, dr3dt2, dt3dr1, dt3dt1, dt3dr2, dt3dt2;
    cv::composeRT(r, t, om, T, r3, t3, dr3dr1, dr3dt1, dr3dr2, dr3dt2, dt3dr1, dt3dt1, dt3dr2,
                  dt3dt2);
    cv::projectPoints(object, r3, t3, K2, D2, projected_right, jac_right);
    residual->create(4 * n, 1, CV_64F);
    *left_sq = 0;
    *right_sq = 0;
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const double lx = projected_left[k].x - static_cast<double>(left_px[k].x);
      const double ly = projected_left[k].y - static_cast<double>(left_px[k].y);
      const double rx = projected_right[k].x - static_cast<double>(right_px[k].x);
      const double ry = projected_right[k].y - static_cast<double>(right_px[k].y);
      residual->at<double>(2 * i) = lx;
      residual->at<double>(2 * i + 1) = ly;
      residual->at<double>(2 * n + 2 * i) = rx;
      residual->at<double>(2 * n + 2 * i + 1) = ry;
      *left_sq += lx * lx + ly * ly;
      *right_sq += rx * rx + ry * ry;
    }
    if (J) {
      J->create(4 * n, 6, CV_64F);
      jac_left.colRange(0, 6).copyTo(J->rowRange(0, 2 * n));
      const cv::Mat d_rot = jac_right.colRange(0, 3);
      const cv::Mat d_tra = jac_right.colRange(3, 6);
      const cv::Mat d_r1 = d_rot * dr3dr1 + d_tra * dt3dr1;
      const cv::Mat d_t1 = d_rot * dr3dt1 + d_tra * dt3dt1;
      d_r1.copyTo(J->rowRange(2 * n, 4 * n).colRange(0, 3));
      d_t1.copyTo(J->rowRange(2 * n, 4 * n).colRange(3, 6));
    }
  };

  cv::Mat residual, J;
  double left_sq = 0, right_sq = 0;
  evaluate(rvec, tvec, &residual, &J, &left_sq, &right_sq);
  double cost = left_sq + right_sq;
  double lambda = 1e-3;
  for (int iteration = 0; iteration < 100 && lambda < 1e10; ++iteration) {
    const cv::Mat JtJ = J.t() * J;
    const cv::Mat Jtr = J.t() * residual;
    cv::Mat damped = JtJ.clone();
    for (int d = 0; d < 6; ++d)
      damped.at<double>(d, d) *= 1.0 + lambda;
    cv::Mat step;
    if (!cv::solve(damped, -Jtr, step, cv::DECOMP_CHOLESKY)) {
      lambda *= 10;
      continue;
    }
    const cv::Mat r_try = rvec + step.rowRange(0, 3);
    const cv::Mat t_try = tvec + step.rowRange(3, 6);
    cv::Mat residual_try;
    double left_try = 0, right_try = 0;
    evaluate(r_try, t_try, &residual_try, nullptr, &left_try, &right_try);
    const double cost_try = left_try + right_try;
    if (cost_try < cost) {
      const bool converged = cost - cost_try < 1e-12 * cost;
      rvec = r_try;
      tvec = t_try;
      cost = cost_try;
      lambda = std::max(lambda / 10, 1e-9);
      evaluate(rvec, tvec, &residual, &J, &left_sq, &right_sq);
      if (converged) break;
    } else {
      lambda *= 10;
    }
  }
  return {left_sq, right_sq};
}

CameraFit FitFromOpenCv(const cv::Mat& K, const cv::Mat& D) {
  CameraFit f;
  f.fx_px = K.at<double>(0, 0);
  f.fy_px = K.at<double>(1, 1);
  f.cx_px = K.at<double>(0, 2);
  f.cy_px = K.at<double>(1, 2);
  const cv::Mat d = D.reshape(1, 1);
  f.radial1 = d.at<double>(0, 0);
  f.radial2 = d.at<double>(0, 1);
  return f;
}

// OpenCV's stereo calibration of the given corners: calibrateCamera per camera (the views
// that camera saw), then stereoCalibrate over the views both saw, intrinsics refined.
bool CalibrateWithOpenCv(const std::vector<cv::Point3d>& board, const CornerSets& left,
                         const CornerSets& right, cv::Size size, int min_views, MethodResult* out,
                         std::string* error) {
  std::vector<cv::Point3f> board_f;
  for (const auto& p : board) {
    board_f.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z));
  }
  const int radial_flags = cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K3;
  const auto start = Clock::now();

  cv::Mat K[2], D[2];
  for (int side = 0; side < 2; ++side) {
    const CornerSets& sets = side == 0 ? left : right;
    std::vector<std::vector<cv::Point3f>> object;
    std::vector<std::vector<cv::Point2f>> image;
    for (const auto& s : sets) {
      if (!s) continue;
      object.push_back(board_f);
      image.push_back(*s);
    }
    if (static_cast<int>(image.size()) < min_views) {
      *error = std::string(side == 0 ? "left" : "right") + " camera: board found in " +
               std::to_string(image.size()) + " images, " + std::to_string(min_views) + " needed";
      return false;
    }
    std::vector<cv::Mat> rvecs, tvecs;
    K[side] = cv::Mat::eye(3, 3, CV_64F);
    D[side] = cv::Mat::zeros(5, 1, CV_64F);
    cv::calibrateCamera(object, image, size, K[side], D[side], rvecs, tvecs, radial_flags);
  }

  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image_left, image_right;
  for (std::size_t v = 0; v < left.size(); ++v) {
    if (!left[v] || !right[v]) continue;
    object.push_back(board_f);
    image_left.push_back(*left[v]);
    image_right.push_back(*right[v]);
  }
  if (static_cast<int>(object.size()) < min_views) {
    *error = "board found in both images of " + std::to_string(object.size()) + " views, " +
             std::to_string(min_views) + " needed";
    return false;
  }
  cv::Mat R, T, E, F;
  out->returned_rms_px = cv::stereoCalibrate(
      object, image_left, image_right, K[0], D[0], K[1], D[1], size, R, T, E, F,
      cv::CALIB_USE_INTRINSIC_GUESS | radial_flags,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6));
  out->solve_ms = MsSince(start);
  K[0].convertTo(K[0], CV_64F);
  K[1].convertTo(K[1], CV_64F);
  D[0].convertTo(D[0], CV_64F);
  D[1].convertTo(D[1], CV_64F);
  R.convertTo(R, CV_64F);
  T.convertTo(T, CV_64F);

  cv::Mat om;
  cv::Rodrigues(R, om);
  double sum_sq[2] = {0, 0};
  for (std::size_t v = 0; v < object.size(); ++v) {
    const auto [l, r] =
        StereoViewResiduals(board, image_left[v], image_right[v], K[0], D[0], K[1], D[1], om, T);
    sum_sq[0] += l;
    sum_sq[1] += r;
  }
  const int per_camera = static_cast<int>(object.size() * board.size());
  out->left = FitFromOpenCv(K[0], D[0]);
  out->right = FitFromOpenCv(K[1], D[1]);
  out->left.observations = per_camera;
  out->right.observations = per_camera;
  out->left.rms_px = std::sqrt(sum_sq[0] / per_camera);
  out->right.rms_px = std::sqrt(sum_sq[1] / per_camera);
  out->rms_px = std::sqrt((sum_sq[0] + sum_sq[1]) / (2.0 * per_camera));
  out->baseline_mm = cv::norm(T) * 1e3;
  out->rotation_deg = RadToDeg(cv::norm(om));
  out->stereo_views = static_cast<int>(object.size());
  return true;
}

CameraFit FitFromPalace(const calib::CameraResult& c) {
  CameraFit f;
  f.fx_px = c.intrinsics.fx_px;
  f.fy_px = c.intrinsics.fy_px;
  f.cx_px = c.intrinsics.cx_px;
  f.cy_px = c.intrinsics.cy_px;
  f.radial1 = c.intrinsics.r1;
  f.radial2 = c.intrinsics.r2;
  f.rms_px = c.rms_px;
  f.observations = c.observations;
  return f;
}

Json CameraJson(const CameraFit& f, bool palace_model) {
  Json j = {{"fx_px", f.fx_px}, {"fy_px", f.fy_px},   {"cx_px", f.cx_px},
            {"cy_px", f.cy_px}, {"rms_px", f.rms_px}, {"observations", f.observations}};
  j[palace_model ? "r1" : "k1"] = f.radial1;
  j[palace_model ? "r2" : "k2"] = f.radial2;
  return j;
}

Json MethodJson(const MethodResult& m, bool palace_model, double reference_rms) {
  Json j = {{"method", m.name},
            {"rms_px", m.rms_px},
            {"rms_ratio_vs_opencv", m.rms_px / reference_rms},
            {"left", CameraJson(m.left, palace_model)},
            {"right", CameraJson(m.right, palace_model)},
            {"baseline_mm", m.baseline_mm},
            {"rotation_deg", m.rotation_deg},
            {"stereo_views", m.stereo_views},
            {"detect_ms", m.detect_ms},
            {"solve_ms", m.solve_ms}};
  if (palace_model) {
    j["distortion_model"] = "CAHVOR, r0 = 0, O = A (fitted r1, r2)";
    j["outliers_dropped"] = m.outliers_dropped;
    j["rms_all_observations_px"] = m.rms_all_observations_px;
  } else {
    j["distortion_model"] = "OpenCV k1, k2 (p1 = p2 = k3 = 0)";
    j["opencv_returned_rms_px"] = m.returned_rms_px;
    j["returned_rms_matches_definition"] =
        std::abs(m.returned_rms_px - m.rms_px) <= kRmsMatchRelTolerance * m.rms_px;
  }
  return j;
}

void PrintRow(const char* name, double rms, double ratio, const CameraFit& l, double right_fx,
              double baseline_mm, double ms) {
  auto cell = [](double v, int decimals) {
    char buffer[32];
    if (std::isnan(v)) {
      std::snprintf(buffer, sizeof buffer, "%s", "-");
    } else {
      std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
    }
    return std::string(buffer);
  };
  std::printf("%-24s %8s %7s %9s %9s %8s %8s %9s %11s %9s\n", name, cell(rms, 4).c_str(),
              cell(ratio, 3).c_str(), cell(l.fx_px, 3).c_str(), cell(l.fy_px, 3).c_str(),
              cell(l.cx_px, 2).c_str(), cell(l.cy_px, 2).c_str(), cell(right_fx, 3).c_str(),
              cell(baseline_mm, 3).c_str(), cell(ms, 1).c_str());
}

// How palace's corners differ from OpenCV's (palace − OpenCV) over the images where both
// found the board. OpenCV may number a view's corners from the opposite end; such images are
// compared with OpenCV's order reversed.
struct CornerDifference {
  int images = 0;
  int points = 0;
  double mean_dx_px = kNoValue, mean_dy_px = kNoValue;
  double rms_px = kNoValue, max_px = kNoValue;
  std::size_t max_view = 0;
  int max_side = 0;
};

CornerDifference CompareCorners(const CornerSets (&palace)[2], const CornerSets (&opencv)[2]) {
  CornerDifference d;
  double sx = 0, sy = 0, sq = 0, max_sq = 0;
  for (int side = 0; side < 2; ++side) {
    for (std::size_t v = 0; v < palace[side].size(); ++v) {
      const auto& p = palace[side][v];
      const auto& o = opencv[side][v];
      if (!p || !o || p->size() != o->size() || p->empty()) continue;
      const std::size_t n = p->size();
      auto offset = [&](std::size_t i, bool reversed) {
        const cv::Point2f& q = (*o)[reversed ? n - 1 - i : i];
        return cv::Point2d(static_cast<double>((*p)[i].x) - static_cast<double>(q.x),
                           static_cast<double>((*p)[i].y) - static_cast<double>(q.y));
      };
      const bool reversed = cv::norm(offset(0, false)) > cv::norm(offset(0, true));
      for (std::size_t i = 0; i < n; ++i) {
        const cv::Point2d e = offset(i, reversed);
        sx += e.x;
        sy += e.y;
        sq += e.dot(e);
        if (e.dot(e) > max_sq) {
          max_sq = e.dot(e);
          d.max_view = v;
          d.max_side = side;
        }
      }
      ++d.images;
      d.points += static_cast<int>(n);
    }
  }
  if (d.points > 0) {
    d.mean_dx_px = sx / d.points;
    d.mean_dy_px = sy / d.points;
    d.rms_px = std::sqrt(sq / d.points);
    d.max_px = std::sqrt(max_sq);
  }
  return d;
}

struct Args {
  std::string board, left, right, json;
  double published_left_fx = kDefaultPublishedLeftFx;
  bool check = false, quiet = false;
};

// The command line (cli_args.hpp); an exit code when the run stops here.
std::optional<int> ParseArgs(int argc, char** argv, Args* a) {
  PALACE_TOOL_ASSIGN_OR_FAIL(
      const tools::CliArgs cli,
      tools::CliArgs::Parse(argc, argv, {"board", "left", "right", "json", "published-left-fx"},
                            {"help", "quiet", "check"}),
      tools::kExitUsage);
  if (cli.Has("help")) {
    std::fputs(kUsage, stdout);
    return tools::kExitOk;
  }
  if (!cli.positional().empty())
    return Fail("unknown argument '" + cli.positional()[0] + "' (see --help)", 2);
  a->board = cli.Get("board");
  a->left = cli.Get("left");
  a->right = cli.Get("right");
  a->json = cli.Get("json");
  a->check = cli.Has("check");
  a->quiet = cli.Has("quiet");
  if (cli.Has("published-left-fx")) {
    auto fx = cli.Number("published-left-fx", 0, 0, 1e9);
    if (!fx || !(*fx > 0))
      return Fail("--published-left-fx needs a positive number of pixels, not '" +
                      cli.Get("published-left-fx") + "'",
                  2);
    a->published_left_fx = *fx;
  }
  return std::nullopt;
}

// The images of every view, loaded once: both methods see the same pixels. [0] left, [1] right.
struct CompareImages {
  std::vector<std::string> files[2];
  std::vector<cv::Mat> images[2];
  camera::ImageSize size;
  std::size_t views() const { return files[0].size(); }
};

// One method's detections: per camera and view, the corners (none where the board was not
// found), and how many images had the board.
struct CornerDetections {
  CornerSets corners[2];
  int found[2] = {0, 0};
};

// The targets --check holds palace to.
struct CompareTargets {
  double reference_rms = kNoValue;  // OpenCV (own corners)
  double rms_ratio = kNoValue, fx_rel_error = kNoValue, baseline_diff_mm = kNoValue;
  bool rms_ok = false, fx_ok = false, baseline_ok = false;
  bool all_ok() const { return rms_ok && fx_ok && baseline_ok; }
};

// --board, which must be a chessboard: OpenCV's side uses findChessboardCorners.
int ParseChessboard(const Args& a, calib::BoardSpec* board) {
  PALACE_TOOL_ASSIGN_OR_FAIL(*board, calib::ParseBoardSpec(a.board), tools::kExitUsage);
  if (board->type != calib::BoardType::kChessboard) {
    return Fail(
        "--board must be a chessboard (chess:COLSxROWS:SQUARE_M): OpenCV's side uses "
        "findChessboardCorners",
        2);
  }
  return tools::kExitOk;
}

int LoadCompareImages(const Args& a, CompareImages* in) {
  PALACE_TOOL_ASSIGN_OR_FAIL(const auto pairs, calib::FindStereoImagePairs(a.left, a.right),
                             tools::kExitFailure);
  for (const auto& [l, r] : pairs) {
    in->files[0].push_back(l);
    in->files[1].push_back(r);
  }
  std::string size_source;
  for (std::size_t i = 0; i < in->views(); ++i) {
    for (int side = 0; side < 2; ++side) {
      PALACE_TOOL_ASSIGN_OR_FAIL(
          cv::Mat image, calib::ReadCalibrationImage(in->files[side][i], &in->size, &size_source),
          tools::kExitFailure);
      in->images[side].push_back(std::move(image));
    }
  }
  return tools::kExitOk;
}

// palace's detections, exactly as palace_calibrate's, as stereo observations and as corner
// sets for OpenCV's solver.
CornerDetections DetectWithPalace(const CompareImages& in, const calib::BoardSpec& board,
                                  bool quiet, calib::StereoObservations* obs,
                                  MethodResult* result) {
  obs->board = board;
  obs->size = in.size;
  CornerDetections detections;
  const auto start = Clock::now();
  for (std::size_t i = 0; i < in.views(); ++i) {
    calib::ViewNotes notes;
    calib::StereoView view =
        calib::DetectStereoView(in.images[0][i], in.images[1][i], board, {}, &notes);
    view.left_name = in.files[0][i];
    view.right_name = in.files[1][i];
    for (int side = 0; side < 2; ++side) {
      const std::string& note = side == 0 ? notes.left_note : notes.right_note;
      if (note.empty()) {
        ++detections.found[side];
      } else if (!quiet) {
        std::cerr << "palace_calib_compare: warning: palace: " << in.files[side][i]
                  << ": board not found, skipped (" << note << ")\n";
      }
    }
    obs->views.push_back(std::move(view));
  }
  result->detect_ms = MsSince(start);
  for (const auto& view : obs->views) {
    for (int side = 0; side < 2; ++side) {
      const auto& px = side == 0 ? view.left_px : view.right_px;
      if (!px) {
        detections.corners[side].emplace_back();
        continue;
      }
      std::vector<cv::Point2f> corners;
      for (const auto& p : *px) {
        corners.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
      }
      detections.corners[side].emplace_back(std::move(corners));
    }
  }
  return detections;
}

// palace's calibration of its observations, as palace_calibrate's.
int CalibrateWithPalace(const calib::StereoObservations& obs,
                        const calib::CalibrationOptions& options, MethodResult* out) {
  const auto start = Clock::now();
  auto calibrated = calib::CalibrateStereo(obs, options);
  out->solve_ms = MsSince(start);
  PALACE_TOOL_ASSIGN_OR_FAIL_CONTEXT(const auto result, std::move(calibrated), tools::kExitFailure,
                                     "palace");
  out->left = FitFromPalace(result.left_camera);
  out->right = FitFromPalace(result.right_camera);
  out->rms_px = result.rms_px;
  out->baseline_mm = result.baseline_m * 1e3;
  out->rotation_deg = RadToDeg(Eigen::AngleAxisd(result.T_left_from_right.R).angle());
  out->outliers_dropped = result.outliers_dropped;
  double sum_sq = 0;
  for (const auto& r : result.residuals)
    sum_sq += r.residual_px.squaredNorm();
  out->rms_all_observations_px =
      result.residuals.empty() ? kNoValue
                               : std::sqrt(sum_sq / static_cast<double>(result.residuals.size()));
  for (const auto& v : result.views)
    out->stereo_views += static_cast<int>(v.used_left && v.used_right);
  return tools::kExitOk;
}

// OpenCV's own detections, as its stereo_calib.cpp sample.
CornerDetections DetectWithOpenCv(const CompareImages& in, const calib::BoardSpec& board,
                                  bool quiet, MethodResult* result) {
  CornerDetections detections;
  const cv::Size pattern(board.cols, board.rows);
  const auto start = Clock::now();
  for (std::size_t i = 0; i < in.views(); ++i) {
    for (int side = 0; side < 2; ++side) {
      std::vector<cv::Point2f> corners;
      const bool found =
          cv::findChessboardCorners(in.images[side][i], pattern, corners,
                                    cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
      if (found) {
        cv::cornerSubPix(
            in.images[side][i], corners, cv::Size(11, 11), cv::Size(-1, -1),
            cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
        detections.corners[side].emplace_back(std::move(corners));
        ++detections.found[side];
      } else {
        detections.corners[side].emplace_back();
        if (!quiet) {
          std::cerr << "palace_calib_compare: warning: OpenCV: " << in.files[side][i]
                    << ": findChessboardCorners failed, skipped\n";
        }
      }
    }
  }
  result->detect_ms = MsSince(start);
  return detections;
}

CompareTargets EvaluateTargets(const Args& a, const MethodResult& palace_result,
                               const MethodResult& opencv_result) {
  CompareTargets t;
  t.reference_rms = opencv_result.rms_px;
  t.rms_ratio = palace_result.rms_px / t.reference_rms;
  t.rms_ok = t.rms_ratio <= kMaxRmsRatio;
  t.fx_rel_error = (palace_result.left.fx_px - a.published_left_fx) / a.published_left_fx;
  t.fx_ok = std::abs(t.fx_rel_error) <= kMaxFxRelError;
  t.baseline_diff_mm = palace_result.baseline_mm - opencv_result.baseline_mm;
  t.baseline_ok = std::abs(t.baseline_diff_mm) <= kMaxBaselineDiffMm;
  return t;
}

// The three methods' results, side by side.
struct CompareResults {
  MethodResult palace, opencv, opencv_palace;
  CornerDetections palace_detections, opencv_detections;
  CornerDifference corner_difference;
  CompareTargets targets;
};

void PrintComparison(const Args& a, const CompareImages& in, const calib::BoardSpec& board,
                     const CompareResults& r) {
  const CompareTargets& t = r.targets;
  std::printf("palace_calib_compare: %zu stereo pairs, board %s, %dx%d px\n", in.views(),
              calib::ToString(board).c_str(), in.size.width_px, in.size.height_px);
  std::printf("  boards found: palace %d left, %d right; OpenCV %d left, %d right\n",
              r.palace_detections.found[0], r.palace_detections.found[1],
              r.opencv_detections.found[0], r.opencv_detections.found[1]);
  std::printf(
      "  rms_px: sqrt(mean over both cameras' observations of |residual|^2); ratio: rms / "
      "OpenCV (own corners) rms\n");
  std::printf("  time ms: calibration only (detection below); palace drops outliers (%d here)\n",
              r.palace.outliers_dropped);
  std::printf("\n%-24s %8s %7s %9s %9s %8s %8s %9s %11s %9s\n", "method", "rms_px", "ratio",
              "left fx", "left fy", "left cx", "left cy", "right fx", "baseline mm", "time ms");
  for (const MethodResult* m : {&r.palace, &r.opencv, &r.opencv_palace}) {
    PrintRow(m->name.c_str(), m->rms_px, m->rms_px / t.reference_rms, m->left, m->right.fx_px,
             m->baseline_mm, m->solve_ms);
  }
  CameraFit published;
  published.fx_px = a.published_left_fx;
  PrintRow("published (left fx)", kNoValue, kNoValue, published, kNoValue, kNoValue, kNoValue);

  std::printf(
      "\nper camera rms_px (left / right): palace %.4f / %.4f, OpenCV %.4f / %.4f, "
      "OpenCV on palace corners %.4f / %.4f\n",
      r.palace.left.rms_px, r.palace.right.rms_px, r.opencv.left.rms_px, r.opencv.right.rms_px,
      r.opencv_palace.left.rms_px, r.opencv_palace.right.rms_px);
  std::printf("palace rms over every observation, outliers included: %.4f px\n",
              r.palace.rms_all_observations_px);
  std::printf("radial terms, left: palace r1 r2 %.5f %.5f; OpenCV k1 k2 %.5f %.5f\n",
              r.palace.left.radial1, r.palace.left.radial2, r.opencv.left.radial1,
              r.opencv.left.radial2);
  std::printf("detection ms: palace %.1f, OpenCV %.1f (%zu images)\n", r.palace.detect_ms,
              r.opencv.detect_ms, 2 * in.views());
  const CornerDifference& d = r.corner_difference;
  std::printf(
      "corners, palace - OpenCV (%d images, %d points): mean (%+.4f, %+.4f) px, rms %.4f "
      "px, max %.4f px (%s)\n",
      d.images, d.points, d.mean_dx_px, d.mean_dy_px, d.rms_px, d.max_px,
      in.files[d.max_side][d.max_view].c_str());
  for (const MethodResult* m : {&r.opencv, &r.opencv_palace}) {
    const bool match =
        std::abs(m->returned_rms_px - m->rms_px) <= kRmsMatchRelTolerance * m->rms_px;
    std::printf(
        "%s: stereoCalibrate returned rms %.5f px, recomputed with projectPoints %.5f "
        "px: %s palace's definition\n",
        m->name.c_str(), m->returned_rms_px, m->rms_px, match ? "matches" : "does NOT match");
  }
  std::printf("\ntarget rms ratio: palace %.4f / OpenCV %.4f = %.4f (<= %.2f): %s\n",
              r.palace.rms_px, t.reference_rms, t.rms_ratio, kMaxRmsRatio,
              t.rms_ok ? "PASS" : "FAIL");
  std::printf("target left fx: palace %.3f vs published %.4f px: %+.3f %% (|.| <= %.0f %%): %s\n",
              r.palace.left.fx_px, a.published_left_fx, t.fx_rel_error * 100, kMaxFxRelError * 100,
              t.fx_ok ? "PASS" : "FAIL");
  std::printf("target baseline: palace %.3f vs OpenCV %.3f mm: %+.3f mm (|.| <= %.0f mm): %s\n",
              r.palace.baseline_mm, r.opencv.baseline_mm, t.baseline_diff_mm, kMaxBaselineDiffMm,
              t.baseline_ok ? "PASS" : "FAIL");
}

Json ComparisonJson(const Args& a, const CompareImages& in, const calib::BoardSpec& board,
                    const CompareResults& r) {
  const CompareTargets& t = r.targets;
  const CornerDifference& d = r.corner_difference;
  Json j;
  j["images"] = {{"left", in.files[0]},
                 {"right", in.files[1]},
                 {"board", calib::ToString(board)},
                 {"width_px", in.size.width_px},
                 {"height_px", in.size.height_px}};
  j["rms_definition"] =
      "sqrt(mean over both cameras' observations of |residual|^2), pixels; palace: its inliers, "
      "OpenCV: every observation (it drops none)";
  j["palace"] = MethodJson(r.palace, true, t.reference_rms);
  j["opencv"] = MethodJson(r.opencv, false, t.reference_rms);
  j["opencv_palace_corners"] = MethodJson(r.opencv_palace, false, t.reference_rms);
  j["corner_difference_palace_minus_opencv"] = {{"images", d.images},
                                                {"points", d.points},
                                                {"mean_dx_px", d.mean_dx_px},
                                                {"mean_dy_px", d.mean_dy_px},
                                                {"rms_px", d.rms_px},
                                                {"max_px", d.max_px},
                                                {"max_image", in.files[d.max_side][d.max_view]}};
  j["published_left_fx_px"] = a.published_left_fx;
  j["targets"] = {{"rms_ratio", t.rms_ratio},
                  {"rms_ratio_max", kMaxRmsRatio},
                  {"rms_ratio_ok", t.rms_ok},
                  {"left_fx_rel_error", t.fx_rel_error},
                  {"left_fx_rel_error_max", kMaxFxRelError},
                  {"left_fx_ok", t.fx_ok},
                  {"baseline_diff_mm", t.baseline_diff_mm},
                  {"baseline_diff_max_mm", kMaxBaselineDiffMm},
                  {"baseline_ok", t.baseline_ok},
                  {"all_ok", t.all_ok()}};
  return j;
}

int Run(int argc, char** argv) {
  Args a;
  if (const std::optional<int> stop = ParseArgs(argc, argv, &a)) return *stop;
  if (a.board.empty() || a.left.empty() || a.right.empty()) {
    std::fputs(kUsage, stderr);
    return Fail("--board, --left and --right are required", 2);
  }
  calib::BoardSpec board;
  if (const int code = ParseChessboard(a, &board); code != tools::kExitOk) return code;
  CompareImages in;
  if (const int code = LoadCompareImages(a, &in); code != tools::kExitOk) return code;
  const cv::Size cv_size(in.size.width_px, in.size.height_px);
  const calib::CalibrationOptions options;  // palace_calibrate's defaults

  CompareResults r;
  r.palace.name = "palace";
  calib::StereoObservations obs;
  r.palace_detections = DetectWithPalace(in, board, a.quiet, &obs, &r.palace);
  if (!a.quiet) std::fprintf(stderr, "palace: calibrating...\n");
  if (const int code = CalibrateWithPalace(obs, options, &r.palace); code != tools::kExitOk)
    return code;

  std::vector<cv::Point3d> board_points;
  for (const auto& p : calib::BoardPoints(board))
    board_points.emplace_back(p.x(), p.y(), p.z());
  r.opencv.name = "OpenCV (own corners)";
  r.opencv_detections = DetectWithOpenCv(in, board, a.quiet, &r.opencv);
  std::string error;
  if (!a.quiet) std::fprintf(stderr, "OpenCV (own corners): calibrating...\n");
  if (!CalibrateWithOpenCv(board_points, r.opencv_detections.corners[0],
                           r.opencv_detections.corners[1], cv_size, options.min_stereo_views,
                           &r.opencv, &error)) {
    return Fail("OpenCV (own corners): " + error);
  }
  r.opencv_palace.name = "OpenCV (palace corners)";
  r.opencv_palace.detect_ms = r.palace.detect_ms;
  if (!a.quiet) std::fprintf(stderr, "OpenCV (palace corners): calibrating...\n");
  if (!CalibrateWithOpenCv(board_points, r.palace_detections.corners[0],
                           r.palace_detections.corners[1], cv_size, options.min_stereo_views,
                           &r.opencv_palace, &error)) {
    return Fail("OpenCV (palace corners): " + error);
  }
  r.corner_difference = CompareCorners(r.palace_detections.corners, r.opencv_detections.corners);
  r.targets = EvaluateTargets(a, r.palace, r.opencv);

  PrintComparison(a, in, board, r);
  if (!a.json.empty()) {
    std::ofstream file(a.json);
    file << ComparisonJson(a, in, board, r).dump(2) << "\n";
    if (!file) return Fail("cannot write " + a.json);
  }
  if (a.check && !r.targets.all_ok()) {
    return Fail("--check: a target failed (see above)");
  }
  return 0;
}

}  // namespace

// Exceptions from the libraries underneath (OpenCV) become messages, not aborts.
int GuardedRun(int argc, char** argv) {
  palace::tools::QuietLibraryLogging(argv[0]);
  try {
    return Run(argc, argv);
  } catch (const cv::Exception& e) {
    return Fail(std::string("OpenCV: ") + e.what());
  } catch (const std::exception& e) {
    return Fail(e.what());
  }
}

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_calib_compare", argc, argv, GuardedRun);
}
