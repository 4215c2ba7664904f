// Camera-model throughput: palace's CAHVOR/CAHV/Tsai projection and unprojection, beside
// OpenCV's projectPoints with the comparable radial model (k1, k2), in one run.
// Each benchmark processes a batch of kPoints points; compare items_per_second.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <random>
#include <vector>

#include "palace/camera/cahvor_model.hpp"
#include "palace/camera/tsai_model.hpp"

namespace {

using namespace palace;
using namespace palace::camera;

constexpr int kPoints = 10000;

CahvorModel Model() {
  return CahvorModel::FromIntrinsics({520, 519, 322, 238, 0.001, -0.002, 0, -0.11, 0.025}, {},
                                     {640, 480});
}

std::vector<Eigen::Vector3d> Points() {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> xy(-0.6, 0.6), z(1, 30);
  std::vector<Eigen::Vector3d> p(kPoints);
  for (auto& v : p) {
    const double d = z(rng);
    const double y = xy(rng), x = xy(rng);  // in this order on every CPU (not one call's)
    v = Eigen::Vector3d(x * d, y * d * 0.75, d);
  }
  return p;
}

std::vector<Eigen::Vector2d> Pixels() {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0, 639), v(0, 479);
  std::vector<Eigen::Vector2d> q(kPoints);
  for (auto& x : q) {
    const double v_px = v(rng), u_px = u(rng);  // in this order on every CPU (not one call's)
    x = Eigen::Vector2d(u_px, v_px);
  }
  return q;
}

void BM_CahvorProject(benchmark::State& state) {
  const CahvorModel m = Model();
  const auto pts = Points();
  Eigen::Vector2d q;
  for (auto _ : state) {
    for (const auto& p : pts) {
      m.Project(p, &q);
      benchmark::DoNotOptimize(q);
    }
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_CahvorProject);

void BM_CahvorProjectWithJacobian(benchmark::State& state) {
  const CahvorModel m = Model();
  const auto pts = Points();
  Eigen::Vector2d q;
  Eigen::Matrix<double, 2, 3> J;
  for (auto _ : state) {
    for (const auto& p : pts) {
      m.Project(p, &q, &J);
      benchmark::DoNotOptimize(J);
    }
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_CahvorProjectWithJacobian);

void BM_CahvorUnproject(benchmark::State& state) {
  const CahvorModel m = Model();
  const auto pix = Pixels();
  Ray ray;
  for (auto _ : state) {
    for (const auto& q : pix) {
      m.Unproject(q, &ray);
      benchmark::DoNotOptimize(ray);
    }
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_CahvorUnproject);

void BM_CahvProject(benchmark::State& state) {
  const CahvModel m = Model().cahv();
  const auto pts = Points();
  Eigen::Vector2d q;
  for (auto _ : state) {
    for (const auto& p : pts) {
      m.Project(p, &q);
      benchmark::DoNotOptimize(q);
    }
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_CahvProject);

void BM_TsaiProject(benchmark::State& state) {
  TsaiModel t;
  t.fx_px = 520;
  t.fy_px = 519;
  t.cx_px = 322;
  t.cy_px = 238;
  t.kappa = 0.1;
  const auto pts = Points();
  Eigen::Vector2d q;
  for (auto _ : state) {
    for (const auto& p : pts) {
      t.Project(p, &q);
      benchmark::DoNotOptimize(q);
    }
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_TsaiProject);

// The peer: OpenCV's batch projection with the same radial family (k1, k2; no tangential).
void BM_OpenCvProjectPoints(benchmark::State& state) {
  const auto pts = Points();
  std::vector<cv::Point3d> object;
  for (const auto& p : pts)
    object.emplace_back(p.x(), p.y(), p.z());
  const cv::Matx33d K(520, 0, 322, 0, 519, 238, 0, 0, 1);
  const std::vector<double> dist = {-0.11, 0.025, 0, 0, 0};
  const cv::Vec3d rvec(0, 0, 0), tvec(0, 0, 0);
  std::vector<cv::Point2d> image;
  for (auto _ : state) {
    cv::projectPoints(object, rvec, tvec, K, dist, image);
    benchmark::DoNotOptimize(image.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_OpenCvProjectPoints);

void BM_OpenCvUndistortPoints(benchmark::State& state) {
  const auto pix = Pixels();
  std::vector<cv::Point2d> image;
  for (const auto& q : pix)
    image.emplace_back(q.x(), q.y());
  const cv::Matx33d K(520, 0, 322, 0, 519, 238, 0, 0, 1);
  const std::vector<double> dist = {-0.11, 0.025, 0, 0, 0};
  std::vector<cv::Point2d> out;
  for (auto _ : state) {
    // OpenCV's default 5 iterations are not exact; 20 iterations approach palace's precision.
    cv::undistortPoints(image, out, K, dist, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT, 20, 0));
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_OpenCvUndistortPoints);

}  // namespace

// main(): bench_main.cpp.
