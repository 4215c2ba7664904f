#include "palace/slad/slad.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <vector>

#include "heap_count.hpp"
#include "palace/sim/stereo_rig.hpp"

namespace palace::slad {
namespace {

// Axis-aligned box in the level frame (north, east, down from the camera), metres.
struct Box {
  Eigen::Vector3d lo, hi;
};

// An analytic scene under the default rig's left camera: ground `height` below the camera,
// tilted by `tilt_deg` about the north axis (rising to the east), boxes standing on it.
struct Scene {
  double height = 12;
  double tilt_deg = 0;
  std::vector<Box> boxes;
  // Gaussian range noise at 35 m, growing as range² (as stereo's), one draw per 6×6-pixel
  // block: stereo's errors are correlated over its matching window.
  double noise_m = 0;
  // Rectangles (north-east, level frame) where the ground lies `pit_depth_m` deeper; their walls
  // are not modelled (a camera sees the floor through them).
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> pits;
  double pit_depth_m = 0.4;
};

cv::Mat RangeImage(const Scene& s, const camera::CahvorModel& model, const ViewGeometry& view) {
  const Eigen::Matrix3d R = view.RLevelFromRig();
  const int W = model.size().width_px, H = model.size().height_px;
  cv::Mat range(H, W, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  const double t = std::tan(s.tilt_deg * 3.14159265358979323846 / 180);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 1);
  cv::Mat block_noise(H / 6 + 1, W / 6 + 1, CV_64FC1);
  for (int i = 0; i < block_noise.rows; ++i)
    for (int j = 0; j < block_noise.cols; ++j)
      block_noise.at<double>(i, j) = s.noise_m * noise(rng);
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      camera::Ray ray;
      if (!model.Unproject(Eigen::Vector2d(x, y), &ray)) continue;
      const Eigen::Vector3d d = R * ray.direction;
      // Ground: down = height − t·east.
      double best = std::numeric_limits<double>::infinity();
      const double denom = d.z() + t * d.y();
      if (denom > 1e-9) best = s.height / denom;
      for (const auto& [lo, hi] : s.pits) {
        const Eigen::Vector3d p = best * d;
        if (p.x() >= lo.x() && p.x() <= hi.x() && p.y() >= lo.y() && p.y() <= hi.y())
          best = (s.height + s.pit_depth_m) / denom;
      }
      for (const Box& b : s.boxes) {  // slab test
        double t0 = 0, t1 = best;
        bool hit = true;
        for (int k = 0; k < 3 && hit; ++k) {
          if (std::abs(d[k]) < 1e-12) {
            hit = 0 >= b.lo[k] && 0 <= b.hi[k];
            continue;
          }
          double a = b.lo[k] / d[k], c = b.hi[k] / d[k];
          if (a > c) std::swap(a, c);
          t0 = std::max(t0, a);
          t1 = std::min(t1, c);
          hit = t0 <= t1;
        }
        if (hit) best = std::min(best, t0);
      }
      if (std::isfinite(best) && best < 200)
        range.at<float>(y, x) = static_cast<float>(best + block_noise.at<double>(y / 6, x / 6) *
                                                              (best / 35) * (best / 35));
    }
  }
  return range;
}

ViewGeometry Nominal() {
  ViewGeometry v;
  v.camera_pitch_rad = DegToRad(-60);  // 30° from vertical, looking north
  return v;
}

// Where the camera's optical axis meets flat ground `height` below.
Eigen::Vector2d AxisOnGround(const camera::CahvorModel& m, const ViewGeometry& v, double height) {
  const Eigen::Vector3d a = v.RLevelFromRig() * m.A();
  return Eigen::Vector2d(a.x(), a.y()) * (height / a.z());
}

Box BoxAt(const Eigen::Vector2d& ne, double size, double tall, double ground_down) {
  return {Eigen::Vector3d(ne.x() - size / 2, ne.y() - size / 2, ground_down - tall),
          Eigen::Vector3d(ne.x() + size / 2, ne.y() + size / 2, ground_down)};
}

TEST(Slad, FlatGroundGivesASiteOnTheGround) {
  const auto rig = sim::DefaultStereoRig();
  const ViewGeometry view = Nominal();
  Scene scene;
  auto slad = Slad::Create(SladOptions{});
  ASSERT_TRUE(slad);
  auto site = slad->Run(RangeImage(scene, rig.left, view), rig.left, view);
  ASSERT_TRUE(site);
  ASSERT_TRUE(site->found) << site->reason;
  EXPECT_NEAR(site->point_level.z(), 12.0, 0.01);
  EXPECT_LT(site->slope_rad, DegToRad(0.1));
  EXPECT_LT(site->roughness_m, 0.01);
  EXPECT_GT(site->confidence, 0.5);
  // The pixel is that point seen through the model.
  Eigen::Vector2d q;
  ASSERT_TRUE(rig.left.Project(view.RLevelFromRig().transpose() * site->point_level, &q));
  EXPECT_LT((q - site->pixel).norm(), 1e-6);
  EXPECT_GE(q.x(), 0);
  EXPECT_LT(q.x(), 640);
  // The elevation map resamples a plane exactly (linear interpolation over the lattice).
  const ElevationMap& e = slad->elevation();
  int checked = 0;
  for (int r = 0; r < e.cells(); r += 7)
    for (int c = 0; c < e.cells(); c += 7) {
      const float z = e.elevation_m.at<float>(r, c);
      if (!std::isfinite(z)) continue;
      EXPECT_NEAR(z, -12.0, 1e-3);
      ++checked;
    }
  EXPECT_GT(checked, 500);
}

TEST(Slad, TheSiteKeepsTheFootprintClearOfEveryBox) {
  const auto rig = sim::DefaultStereoRig();
  const ViewGeometry view = Nominal();
  const Eigen::Vector2d centre = AxisOnGround(rig.left, view, 12);
  Scene scene;
  // A field of 0.4 m boxes every 2.6 m (gaps 2.2 m: no lander fits) with one 7 m clearing
  // off-centre.
  const Eigen::Vector2d clearing = centre + Eigen::Vector2d(1.5, -2.0);
  for (double n = -12; n <= 12; n += 2.6)
    for (double e = -12; e <= 12; e += 2.6) {
      const Eigen::Vector2d p = centre + Eigen::Vector2d(n, e);
      if ((p - clearing).norm() < 3.5 + 0.3) continue;
      scene.boxes.push_back(BoxAt(p, 0.4, 0.4, 12));
    }
  auto slad = Slad::Create(SladOptions{});
  ASSERT_TRUE(slad);
  auto site = slad->Run(RangeImage(scene, rig.left, view), rig.left, view);
  ASSERT_TRUE(site);
  ASSERT_TRUE(site->found) << site->reason;
  const Eigen::Vector2d ne = site->point_level.head<2>();
  double nearest = 1e9;  // footprint edge to the nearest box edge
  for (const Box& b : scene.boxes) {
    const double dn = std::max({b.lo.x() - ne.x(), 0.0, ne.x() - b.hi.x()});
    const double de = std::max({b.lo.y() - ne.y(), 0.0, ne.y() - b.hi.y()});
    nearest = std::min(nearest, std::hypot(dn, de));
  }
  EXPECT_GT(nearest, 1.5) << "site at " << ne.transpose();
  EXPECT_LT((ne - clearing).norm(), 2.0);
  EXPECT_GE(site->clearance_m, 1.5 + site->distance_margin_m);
}

// The flight loop decides a frame every 100 ms: after the first frame of a grid size, SLAD must
// not touch the heap (its images, OpenCV's included, are reused; the ones checked here must
// keep their buffers).
TEST(Slad, AFrameAfterTheFirstAllocatesNothing) {
  const auto rig = sim::DefaultStereoRig();
  const ViewGeometry view = Nominal();
  Scene scene;
  const Eigen::Vector2d centre = AxisOnGround(rig.left, view, 12);
  for (double e = -6; e <= 6; e += 3)
    scene.boxes.push_back(BoxAt(centre + Eigen::Vector2d(4, e), 0.6, 0.5, 12));
  const cv::Mat range = RangeImage(scene, rig.left, view);
  auto slad = Slad::Create(SladOptions{});
  ASSERT_TRUE(slad);
  ASSERT_TRUE(slad->Run(range, rig.left, view));  // rays, buffers
  const HazardMaps& maps = slad->maps();
  const std::vector<const cv::Mat*> images = {&slad->elevation().elevation_m,
                                              &maps.filled_m,
                                              &maps.smoothed_m,
                                              &maps.slope_rad,
                                              &maps.roughness_m,
                                              &maps.hazard,
                                              &maps.distance_m,
                                              &maps.cost,
                                              &maps.smoothed_cost};
  std::vector<const uchar*> buffers;
  for (const cv::Mat* m : images)
    buffers.push_back(m->data);
  tools::StartCountingAllocations();
  auto site = slad->Run(range, rig.left, view);
  const long allocations = tools::StopCountingAllocations();
  ASSERT_TRUE(site);
  ASSERT_TRUE(site->found) << site->reason;
  EXPECT_EQ(allocations, 0);
  for (std::size_t i = 0; i < images.size(); ++i)
    EXPECT_EQ(images[i]->data, buffers[i]) << "image " << i << " was made again";
}

// The nearest hazard cell to a level-frame point, metres (the hazard map's cell centres).
double NearestHazard(const Slad& slad, const Eigen::Vector2d& ne) {
  const ElevationMap& e = slad.elevation();
  const HazardMaps& m = slad.maps();
  double best = 1e9;
  for (int r = 0; r < e.cells(); ++r)
    for (int c = 0; c < e.cells(); ++c)
      if (m.hazard.at<std::uint8_t>(r, c) && std::isfinite(e.elevation_m.at<float>(r, c)))
        best = std::min(best, (e.CellCenter(r, c) - ne).norm());
  return best;
}

// Bare ground beside a car is not a hazard because the roughness plane through it leans on the
// car: the hazards end at the obstacle (within the Z̄ window), not half a plane window beyond it.
// A pit is outlined by hazards as an obstacle is (its rim stands above the plane the pit lowers),
// and the site keeps its footprint off it.
TEST(Slad, HazardsEndAtTheObstacleButPitsStay) {
  const auto rig = sim::DefaultStereoRig();
  const ViewGeometry view = Nominal();
  const Eigen::Vector2d centre = AxisOnGround(rig.left, view, 12);
  Scene scene;
  scene.boxes.push_back(BoxAt(centre, 2.0, 1.5, 12));          // a car-sized block, 2 m square
  const Eigen::Vector2d pit = centre + Eigen::Vector2d(0, 5);  // 0.8 m square, 0.4 m deep
  scene.pits.push_back({pit - Eigen::Vector2d(0.4, 0.4), pit + Eigen::Vector2d(0.4, 0.4)});
  auto slad = Slad::Create(SladOptions{});
  ASSERT_TRUE(slad);
  auto site = slad->Run(RangeImage(scene, rig.left, view), rig.left, view);
  ASSERT_TRUE(site);
  // The block's south face (towards the camera, in full view) and its east and west faces: the
  // ground 0.3 m out is clear; hazards start at the face (to a cell or two, inside or out).
  for (const Eigen::Vector2d& out :
       {Eigen::Vector2d(-1.3, 0), Eigen::Vector2d(-0.5, 1.3), Eigen::Vector2d(-0.5, -1.3)}) {
    const Eigen::Vector2d p = centre + out;
    EXPECT_GT(NearestHazard(*slad, p), 0.05) << out.transpose();
    EXPECT_LT(NearestHazard(*slad, p), 0.45) << out.transpose();  // the face, to a cell or two
  }
  for (const Eigen::Vector2d& edge : {Eigen::Vector2d(0.4, 0), Eigen::Vector2d(-0.4, 0),
                                      Eigen::Vector2d(0, 0.4), Eigen::Vector2d(0, -0.4)})
    EXPECT_LT(NearestHazard(*slad, pit + edge), 0.1) << edge.transpose();
  ASSERT_TRUE(site->found) << site->reason;
  const Eigen::Vector2d ne = site->point_level.head<2>();
  const double dn = std::max({pit.x() - 0.4 - ne.x(), 0.0, ne.x() - pit.x() - 0.4});
  const double de = std::max({pit.y() - 0.4 - ne.y(), 0.0, ne.y() - pit.y() - 0.4});
  EXPECT_GT(std::hypot(dn, de), 1.5) << "site at " << ne.transpose();
}

// A pit right beside a wall, inside the wall's fringe (within the roughness plane's window of
// it): the fringe test must not clear it. Its floor cells are exempt as the wall's fringe, but its
// rim, which the pit tilts and lowers the plane under, stands above its own plane and stays a
// hazard, and the site's footprint check would reject the floor besides. A 3.5 × 4.8 m chamber
// between 0.5 m walls, room for the footprint only in its middle, with a 0.35 × 1 m pit, 0.4 m
// deep, 5 cm from the east wall: every footprint with room from the walls covers part of the pit,
// so there is no safe site.
TEST(Slad, APitInAnObstaclesFringeStillKeepsTheFootprintOff) {
  const auto rig = sim::DefaultStereoRig();
  const ViewGeometry view = Nominal();
  const Eigen::Vector2d c = AxisOnGround(rig.left, view, 12);
  Scene scene;
  auto wall = [&](double n0, double n1, double e0, double e1) {  // offsets from c, 0.5 m tall
    scene.boxes.push_back(
        {Eigen::Vector3d(c.x() + std::min(n0, n1), c.y() + std::min(e0, e1), 12 - 0.5),
         Eigen::Vector3d(c.x() + std::max(n0, n1), c.y() + std::max(e0, e1), 12)});
  };
  // Beside the chamber and beyond its ends, 1.5 m walls with 1 m gaps: no room anywhere else.
  for (const double side : {-1.0, 1.0}) {
    for (double inner = 1.75; inner < 30; inner += 2.5)
      wall(-30, 30, side * inner, side * (inner + 1.5));
    for (double inner = 2.4; inner < 30; inner += 2.5)
      wall(side * inner, side * (inner + 1.5), -1.75, 1.75);
  }
  const Eigen::Vector2d lo = c + Eigen::Vector2d(-0.5, 1.35), hi = c + Eigen::Vector2d(0.5, 1.70);
  scene.pits.push_back({lo, hi});
  auto slad = Slad::Create(SladOptions{});
  ASSERT_TRUE(slad);
  auto site = slad->Run(RangeImage(scene, rig.left, view), rig.left, view);
  ASSERT_TRUE(site);
  if (site->found) {
    const Eigen::Vector2d ne = site->point_level.head<2>();
    const double dn = std::max({lo.x() - ne.x(), 0.0, ne.x() - hi.x()});
    const double de = std::max({lo.y() - ne.y(), 0.0, ne.y() - hi.y()});
    EXPECT_GT(std::hypot(dn, de), 1.5) << "site at " << (ne - c).transpose();
  }
  EXPECT_FALSE(site->found) << "site at " << (site->point_level.head<2>() - c).transpose();
}

TEST(Slad, NoClearingMeansNoSite) {
  const auto rig = sim::DefaultStereoRig();
  const ViewGeometry view = Nominal();
  const Eigen::Vector2d centre = AxisOnGround(rig.left, view, 12);
  Scene scene;
  for (double n = -14; n <= 14; n += 2.6)  // gaps of 2.2 m everywhere (73 % of the base)
    for (double e = -14; e <= 14; e += 2.6)
      scene.boxes.push_back(BoxAt(centre + Eigen::Vector2d(n, e), 0.4, 0.5, 12));
  auto slad = Slad::Create(SladOptions{});
  ASSERT_TRUE(slad);
  auto site = slad->Run(RangeImage(scene, rig.left, view), rig.left, view);
  ASSERT_TRUE(site);
  EXPECT_FALSE(site->found) << "site at " << site->point_level.transpose();
  EXPECT_FALSE(site->reason.empty());
  // "No site" still says what the ground was judged with: near the floor from 12 m (the median
  // over the seen ground, whose far part the range noise lifts a little).
  EXPECT_GE(site->roughness_limit_m, 0.15 - 1e-6);
  EXPECT_LE(site->roughness_limit_m, 0.2);
}

TEST(Slad, SlopeAboveTheLimitIsAHazard) {
  const auto rig = sim::DefaultStereoRig();
  const ViewGeometry view = Nominal();
  auto slad = Slad::Create(SladOptions{});
  ASSERT_TRUE(slad);
  Scene gentle;
  gentle.tilt_deg = 10;
  auto a = slad->Run(RangeImage(gentle, rig.left, view), rig.left, view);
  ASSERT_TRUE(a);
  ASSERT_TRUE(a->found) << a->reason;
  EXPECT_NEAR(RadToDeg(a->slope_rad), 10.0, 0.2);
  Scene steep;
  steep.tilt_deg = 20;
  auto b = slad->Run(RangeImage(steep, rig.left, view), rig.left, view);
  ASSERT_TRUE(b);
  EXPECT_FALSE(b->found);
}

// Flat ground 20 m down with range noise: the model predicts 35² · 0.1 / 520 ≈ 0.24 m at 35 m
// for 0.1 px; the scene has a quarter more (the model's k = 4 leaves room for that).
Scene NoisyGround(double height) {
  Scene far;
  far.height = height;
  far.noise_m = 0.3;
  return far;
}

TEST(Slad, TheRoughnessLimitRisesWithRangeNoise) {
  const auto rig = sim::DefaultStereoRig();
  const ViewGeometry view = Nominal();
  Scene far = NoisyGround(20);
  const cv::Mat range = RangeImage(far, rig.left, view);
  SladOptions fixed;
  fixed.dynamic_roughness = false;
  auto strict = Slad::Create(fixed);
  ASSERT_TRUE(strict);
  auto a = strict->Run(range, rig.left, view);
  ASSERT_TRUE(a);
  EXPECT_FALSE(a->found);  // the thesis's Fig. 4.22: noise reads as roughness above 12 m
  EXPECT_NEAR(a->roughness_limit_m, 0.15, 1e-6);  // judged with the fixed limit
  auto dynamic = Slad::Create(SladOptions{});
  ASSERT_TRUE(dynamic);
  auto b = dynamic->Run(range, rig.left, view);
  ASSERT_TRUE(b);
  ASSERT_TRUE(b->found) << b->reason;
  EXPECT_GT(b->roughness_limit_m, 0.15);
  EXPECT_LE(b->roughness_limit_m, 0.3 + 1e-6);  // the ceiling
  EXPECT_NEAR(b->point_level.z(), 20.0, 0.2);
  // From 30 m the same camera noise would need a limit above the ceiling: not judged, and
  // the reason says to descend.
  far.height = 30;
  auto c = dynamic->Run(RangeImage(far, rig.left, view), rig.left, view);
  ASSERT_TRUE(c);
  EXPECT_FALSE(c->found);
  EXPECT_NE(c->reason.find("descend"), std::string::npos) << c->reason;
  EXPECT_TRUE(c->descend);
}

// Frames averaged while hovering count as n / (1 + (n − 1)ρ) independent ones in the noise
// model, so the same range map is judged with a lower limit; nonsense frame counts are refused.
TEST(Slad, AveragedFramesLowerTheRoughnessLimit) {
  RangeNoiseModel model;
  const double one = model.RangeSigma_m(30);
  model.frames = 4;  // ρ = 0.4: 4 / 2.2 = 1.8 independent frames
  EXPECT_NEAR(model.RangeSigma_m(30) / one, std::sqrt(2.2 / 4), 1e-12);
  const auto rig = sim::DefaultStereoRig();
  const ViewGeometry view = Nominal();
  const cv::Mat range = RangeImage(NoisyGround(20), rig.left, view);
  double limit[2] = {0, 0};
  for (const int frames : {1, 4}) {
    SladOptions o;
    o.noise.frames = frames;
    auto slad = Slad::Create(o);
    ASSERT_TRUE(slad);
    auto site = slad->Run(range, rig.left, view);
    ASSERT_TRUE(site);
    ASSERT_TRUE(site->found) << site->reason;
    limit[frames == 4] = site->roughness_limit_m;
  }
  EXPECT_LT(limit[1], limit[0]);
  EXPECT_GT(limit[0], 0.15);
  SladOptions bad;
  bad.noise.frames = 0;
  auto refused = Slad::Create(bad);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("frames"), std::string::npos);
}

// The stereo's estimate of a frame's disparity error (a dim or noisy frame) raises the noise
// model's σ_d where it is larger than the calibration and never lowers it; the site reports the
// σ_d in force, and the estimate holds until set again.
TEST(Slad, AMeasuredDisparityErrorAboveTheCalibrationRaisesTheLimit) {
  RangeNoiseModel model;
  model.measured_disparity_sigma_px = 0.05;
  EXPECT_DOUBLE_EQ(model.DisparitySigma_px(), 0.1);
  model.measured_disparity_sigma_px = 0.25;
  EXPECT_DOUBLE_EQ(model.DisparitySigma_px(), 0.25);
  EXPECT_NEAR(model.RangeSigma_m(30) / RangeNoiseModel{}.RangeSigma_m(30), 2.5, 1e-12);

  const auto rig = sim::DefaultStereoRig();
  const ViewGeometry view = Nominal();
  const cv::Mat range = RangeImage(NoisyGround(15), rig.left, view);
  auto slad = Slad::Create(SladOptions{});
  ASSERT_TRUE(slad);
  // The site for a measured σ_d (NaN: none).
  const auto site_with = [&](double measured_px) {
    EXPECT_TRUE(slad->SetMeasuredDisparitySigma(measured_px));
    auto site = slad->Run(range, rig.left, view);
    EXPECT_TRUE(site);
    return site ? *site : SladSite{};
  };
  const double none = std::numeric_limits<double>::quiet_NaN();
  const SladSite calibrated = site_with(none);
  ASSERT_TRUE(calibrated.found) << calibrated.reason;
  EXPECT_DOUBLE_EQ(calibrated.disparity_sigma_px, 0.1);
  const SladSite clean = site_with(0.05);  // a clean frame: no change
  EXPECT_DOUBLE_EQ(clean.disparity_sigma_px, 0.1);
  EXPECT_DOUBLE_EQ(clean.roughness_limit_m, calibrated.roughness_limit_m);
  const SladSite dim = site_with(0.15);
  ASSERT_TRUE(dim.found) << dim.reason;
  EXPECT_DOUBLE_EQ(dim.disparity_sigma_px, 0.15);
  EXPECT_GT(dim.roughness_limit_m, calibrated.roughness_limit_m);
  EXPECT_LE(dim.roughness_limit_m, 0.3 + 1e-6);
  // So noisy that the ground cannot be judged: descend.
  const SladSite dark = site_with(1.0);
  EXPECT_FALSE(dark.found);
  EXPECT_NE(dark.reason.find("descend"), std::string::npos) << dark.reason;
  EXPECT_TRUE(dark.descend);
  EXPECT_FALSE(dim.descend);
  // The estimate holds until set again; NaN clears it.
  EXPECT_DOUBLE_EQ(slad->Run(range, rig.left, view)->disparity_sigma_px, 1.0);
  EXPECT_DOUBLE_EQ(site_with(none).roughness_limit_m, calibrated.roughness_limit_m);
  for (const double bad : {0.0, -0.1, 11.0, std::numeric_limits<double>::infinity()}) {
    const Status st = slad->SetMeasuredDisparitySigma(bad);
    ASSERT_FALSE(st) << bad;
    EXPECT_NE(st.error().message.find("measured disparity sigma"), std::string::npos);
  }
  SladOptions o;
  o.noise.measured_disparity_sigma_px = -1;
  EXPECT_FALSE(Slad::Create(o));
}

// A real stereo range map's imperfections, drawn per pixel: isolated invalid pixels (what
// uniqueness and left–right checks leave) and outliers, single wrong disparities off by
// 0.5–8 px either way (the rig's f·b = 520 px·m), independent of one another.
cv::Mat Imperfect(const cv::Mat& range, double invalid_fraction, double outlier_fraction,
                  std::uint32_t seed) {
  cv::Mat out = range.clone();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1), offset_px(0.5, 8);
  constexpr double kFocalBaseline = 520;
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      float& r = out.at<float>(y, x);
      const double draw = u(rng);
      if (!std::isfinite(r)) continue;
      if (draw < invalid_fraction) {
        r = std::numeric_limits<float>::quiet_NaN();
      } else if (draw < invalid_fraction + outlier_fraction) {
        const double d = kFocalBaseline / double{r} + (u(rng) < 0.5 ? -1 : 1) * offset_px(rng);
        r = d > 1 ? static_cast<float>(kFocalBaseline / d)
                  : std::numeric_limits<float>::quiet_NaN();
      }
    }
  return out;
}

// The distance from the footprint's edge (base 3 m) at the site to the nearest box's edge.
double FootprintToNearestBox(const std::vector<Box>& boxes, const Eigen::Vector2d& ne) {
  double nearest = 1e9;
  for (const Box& b : boxes) {
    const double dn = std::max({b.lo.x() - ne.x(), 0.0, ne.x() - b.hi.x()});
    const double de = std::max({b.lo.y() - ne.y(), 0.0, ne.y() - b.hi.y()});
    nearest = std::min(nearest, std::hypot(dn, de) - 1.5);
  }
  return nearest;
}

// Issue 24's family: 0–5 % isolated invalid pixels and 0–2 % outliers over flat ground from 12 m
// and 20 m, with and without boxes. Open ground keeps its site at every level; a field of 0.3 m
// cubes every 2.6 m with one clearing still has every cube kept out of the footprint, and one
// 0.3 m cube on the otherwise best ground is refused.
TEST(Slad, ImperfectRangeMapsKeepOpenGroundAndStillRefuseEveryBox) {
  const auto rig = sim::DefaultStereoRig();
  const ViewGeometry view = Nominal();
  auto slad = Slad::Create(SladOptions{});
  ASSERT_TRUE(slad);
  for (const double height : {12.0, 20.0}) {
    const Eigen::Vector2d centre = AxisOnGround(rig.left, view, height);
    Scene open;
    open.height = height;
    Scene field = open;
    const Eigen::Vector2d clearing = centre + Eigen::Vector2d(1.5, -2.0);
    for (double n = -12; n <= 12; n += 2.6)
      for (double e = -12; e <= 12; e += 2.6) {
        const Eigen::Vector2d p = centre + Eigen::Vector2d(n, e);
        if ((p - clearing).norm() < 3.5 + 0.3) continue;
        field.boxes.push_back(BoxAt(p, 0.3, 0.3, height));
      }
    const cv::Mat open_range = RangeImage(open, rig.left, view);
    const cv::Mat field_range = RangeImage(field, rig.left, view);
    // Where open ground's site lands with a perfect map: one cube is put there.
    auto best = slad->Run(open_range, rig.left, view);
    ASSERT_TRUE(best && best->found) << (best ? best->reason : best.error().message);
    Scene lone = open;
    lone.boxes.push_back(BoxAt(best->point_level.head<2>(), 0.3, 0.3, height));
    const cv::Mat lone_range = RangeImage(lone, rig.left, view);
    // The cube seen as nothing at all (every pixel on it invalid, and its occlusion shadow):
    // unknown ground that wide still hides a hazard.
    cv::Mat unseen_cube = lone_range.clone();
    for (int y = 0; y < unseen_cube.rows; ++y)
      for (int x = 0; x < unseen_cube.cols; ++x)
        if (std::abs(lone_range.at<float>(y, x) - open_range.at<float>(y, x)) > 0.01f)
          unseen_cube.at<float>(y, x) = std::numeric_limits<float>::quiet_NaN();
    auto hidden = slad->Run(unseen_cube, rig.left, view);
    ASSERT_TRUE(hidden);
    if (hidden->found) {
      EXPECT_GT(FootprintToNearestBox(lone.boxes, hidden->point_level.head<2>()), 0) << height;
    }
    for (const double invalid : {0.0, 0.01, 0.025, 0.05})
      for (const double outliers : {0.0, 0.01, 0.02}) {
        const std::string level = "height " + std::to_string(height) + " m, invalid " +
                                  std::to_string(invalid) + ", outliers " +
                                  std::to_string(outliers);
        const auto seed = static_cast<std::uint32_t>(1000 * invalid + 100 * outliers + height);
        auto a = slad->Run(Imperfect(open_range, invalid, outliers, seed), rig.left, view);
        ASSERT_TRUE(a) << level;
        EXPECT_TRUE(a->found) << level << ": " << a->reason;
        EXPECT_NEAR(a->point_level.z(), height, 0.1) << level;
        auto b = slad->Run(Imperfect(field_range, invalid, outliers, seed + 1), rig.left, view);
        ASSERT_TRUE(b) << level;
        if (b->found) {
          EXPECT_GT(FootprintToNearestBox(field.boxes, b->point_level.head<2>()), 0) << level;
        }
        auto c = slad->Run(Imperfect(lone_range, invalid, outliers, seed + 2), rig.left, view);
        ASSERT_TRUE(c) << level;
        if (c->found) {
          EXPECT_GT(FootprintToNearestBox(lone.boxes, c->point_level.head<2>()), 0) << level;
        }
        std::printf("[slad] %s: open %s, field %s, lone cube %s\n", level.c_str(),
                    a->found ? "site" : "none", b->found ? "site" : "none",
                    c->found ? "site" : "none");
      }
  }
}

TEST(Slad, EmptyOrHoleOnlyMapsGiveNoSiteNeverOne) {
  const auto rig = sim::DefaultStereoRig();
  auto slad = Slad::Create(SladOptions{});
  ASSERT_TRUE(slad);
  cv::Mat holes(480, 640, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  auto a = slad->Run(holes, rig.left, Nominal());
  ASSERT_TRUE(a);
  EXPECT_FALSE(a->found);
  EXPECT_NE(a->reason.find("no range data"), std::string::npos);
  EXPECT_TRUE(std::isnan(a->roughness_limit_m));  // nothing judged
  auto b = slad->Run(cv::Mat(), rig.left, Nominal());
  ASSERT_TRUE(b);
  EXPECT_FALSE(b->found);
}

TEST(Slad, RefusesBadInputsWithTheirNames) {
  const auto rig = sim::DefaultStereoRig();
  auto slad = Slad::Create(SladOptions{});
  ASSERT_TRUE(slad);
  ViewGeometry nan_view = Nominal();
  nan_view.attitude.roll_rad = std::numeric_limits<double>::quiet_NaN();
  cv::Mat range(480, 640, CV_32FC1, cv::Scalar(10));
  auto a = slad->Run(range, rig.left, nan_view);
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().message.find("roll"), std::string::npos);
  auto b = slad->Run(cv::Mat(240, 320, CV_32FC1, cv::Scalar(10)), rig.left, Nominal());
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("320x240"), std::string::npos);
  SladOptions o;
  o.elevation.grid_cells = 5000;
  auto c = Slad::Create(o);
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("grid"), std::string::npos);
}

}  // namespace
}  // namespace palace::slad
