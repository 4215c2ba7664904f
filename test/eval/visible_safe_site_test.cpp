#include "palace/eval/visible_safe_site.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "eval_scene.hpp"
#include "palace/eval/visibility.hpp"

namespace palace::eval {
namespace {

constexpr double kBorderPx = 6.5;

// The box world's truth on an 8 m grid round the box, seen by the nadir pair.
class VisibleSafeSite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    s_world = new sim::World(test::BoxWorld());
    s_caster = new sim::WorldRayCaster(*s_world);
    s_rig = new sim::PosedRig(test::NadirRig());
    auto truth = sim::ComputeLandingTruth(*s_world, sim::LanderSpec{}, test::GridAroundBox(8.0));
    ASSERT_TRUE(truth) << truth.error().message;
    s_truth = new sim::LandingTruth(std::move(*truth));
    s_image = new sim::ImageLandingTruth(
        sim::LandingTruthInImage(*s_truth, test::PointImage(s_rig->left, *s_caster)));
  }
  static void TearDownTestSuite() {
    delete s_image;
    delete s_truth;
    delete s_rig;
    delete s_caster;
    delete s_world;
  }
  static sim::World* s_world;
  static sim::WorldRayCaster* s_caster;
  static sim::PosedRig* s_rig;
  static sim::LandingTruth* s_truth;
  static sim::ImageLandingTruth* s_image;
};
sim::World* VisibleSafeSite::s_world = nullptr;
sim::WorldRayCaster* VisibleSafeSite::s_caster = nullptr;
sim::PosedRig* VisibleSafeSite::s_rig = nullptr;
sim::LandingTruth* VisibleSafeSite::s_truth = nullptr;
sim::ImageLandingTruth* VisibleSafeSite::s_image = nullptr;

TEST_F(VisibleSafeSite, InFullViewTheRoomiestIsTheGridsCornerAtItsDistanceFromTheDilatedBox) {
  auto site = BestVisibleSafeSite(*s_truth, *s_image, *s_rig, *s_caster, 1, kBorderPx);
  ASSERT_TRUE(site) << site.error().message;
  ASSERT_TRUE(site->has_value());
  // Every footprint on the grid is in view, so the roomiest visible site is the truth's
  // roomiest: a corner cell, (3.975, 3.975) from the box's centre; the unsafe region is the
  // 1 × 1 m box grown by half the 3 m base, so its clearance is |corner − box corner| − 1.5.
  EXPECT_DOUBLE_EQ((*site)->clearance_m, s_truth->best_clearance_m());
  const double analytic_m = std::sqrt(2.0) * (3.975 - 0.5) - 1.5;
  EXPECT_NEAR((*site)->clearance_m, analytic_m, 0.08);
  EXPECT_NEAR(std::abs((*site)->centre_ned_m.x()), 3.975, 0.1);
  EXPECT_NEAR(std::abs((*site)->centre_ned_m.y()), 3.975, 0.1);
  EXPECT_DOUBLE_EQ((*site)->centre_ned_m.z(), 0.0);  // on the ground
  EXPECT_TRUE(s_truth->safe.at<unsigned char>((*site)->row, (*site)->col));
  const Eigen::Vector2d ne = s_truth->CellCenter((*site)->row, (*site)->col);
  EXPECT_DOUBLE_EQ(ne.x(), (*site)->centre_ned_m.x());
  EXPECT_DOUBLE_EQ(ne.y(), (*site)->centre_ned_m.y());
}

TEST_F(VisibleSafeSite, AStrideTriesFewerCellsAndFindsNoRoomierOne) {
  auto every = BestVisibleSafeSite(*s_truth, *s_image, *s_rig, *s_caster, 1, kBorderPx);
  auto fourth = BestVisibleSafeSite(*s_truth, *s_image, *s_rig, *s_caster, 4, kBorderPx);
  ASSERT_TRUE(every && fourth);
  ASSERT_TRUE(every->has_value() && fourth->has_value());
  EXPECT_LE((*fourth)->clearance_m, (*every)->clearance_m);
  EXPECT_GT((*fourth)->clearance_m, (*every)->clearance_m - 0.2);  // 4 cells of 5 cm away
  EXPECT_EQ((*fourth)->row % 4, 2);                                // from stride / 2
  EXPECT_EQ((*fourth)->col % 4, 2);
}

TEST_F(VisibleSafeSite, ASiteHiddenFromTheCamerasIsPassedOver) {
  auto open = BestVisibleSafeSite(*s_truth, *s_image, *s_rig, *s_caster, 1, kBorderPx);
  ASSERT_TRUE(open && open->has_value());
  // A 12 m column over that site in the cameras' world (not the truth's: off the truth, as a
  // hazard outside the grid would be) hides it; the next roomiest must be seen by both.
  sim::World hidden_world = *s_world;
  sim::BoxSpec column;
  column.center_ne_m = (*open)->centre_ned_m.head<2>();
  column.size_m = Eigen::Vector3d(0.6, 0.6, 12.0);
  hidden_world.boxes.push_back(column);
  const sim::WorldRayCaster hidden(hidden_world);
  EXPECT_FALSE(SeesPoint(s_rig->left, hidden, (*open)->centre_ned_m, kBorderPx));
  auto other = BestVisibleSafeSite(*s_truth, *s_image, *s_rig, hidden, 1, kBorderPx);
  ASSERT_TRUE(other) << other.error().message;
  ASSERT_TRUE(other->has_value());
  EXPECT_NE((*other)->row * 1000 + (*other)->col, (*open)->row * 1000 + (*open)->col);
  EXPECT_LE((*other)->clearance_m, (*open)->clearance_m);
  EXPECT_TRUE(SeesPoint(s_rig->left, hidden, (*other)->centre_ned_m, kBorderPx));
  EXPECT_TRUE(SeesPoint(s_rig->right, hidden, (*other)->centre_ned_m, kBorderPx));
}

TEST_F(VisibleSafeSite, NoneWhenTheLeftImageShowsNoSafeCell) {
  sim::ImageLandingTruth unsafe;
  unsafe.safe_u8 = cv::Mat(s_image->safe_u8.size(), CV_8UC1, cv::Scalar(0));
  auto site = BestVisibleSafeSite(*s_truth, unsafe, *s_rig, *s_caster, 1, kBorderPx);
  ASSERT_TRUE(site) << site.error().message;
  EXPECT_FALSE(site->has_value());
}

TEST_F(VisibleSafeSite, NoneWhenNoFootprintFitsInsideTheBorder) {
  // 100 px of border leave a 120 × 40 px window: 9 × 3 m of ground, no 3 m footprint's rim
  // in both images.
  auto site = BestVisibleSafeSite(*s_truth, *s_image, *s_rig, *s_caster, 1, 100.0);
  ASSERT_TRUE(site) << site.error().message;
  EXPECT_FALSE(site->has_value());
}

TEST_F(VisibleSafeSite, BadArgumentsAreNamed) {
  auto zero_stride = BestVisibleSafeSite(*s_truth, *s_image, *s_rig, *s_caster, 0, kBorderPx);
  ASSERT_FALSE(zero_stride);
  EXPECT_EQ(zero_stride.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(zero_stride.error().message.find("stride"), std::string::npos);
  EXPECT_FALSE(BestVisibleSafeSite(*s_truth, *s_image, *s_rig, *s_caster, 1, -1.0));
  EXPECT_FALSE(BestVisibleSafeSite(*s_truth, *s_image, *s_rig, *s_caster, 1, NAN));
  sim::ImageLandingTruth small;
  small.safe_u8 = cv::Mat(10, 10, CV_8UC1, cv::Scalar(255));
  auto wrong_image = BestVisibleSafeSite(*s_truth, small, *s_rig, *s_caster, 1, kBorderPx);
  ASSERT_FALSE(wrong_image);
  EXPECT_NE(wrong_image.error().message.find("320 x 240"), std::string::npos);
  EXPECT_FALSE(BestVisibleSafeSite(sim::LandingTruth{}, *s_image, *s_rig, *s_caster, 1, kBorderPx));
}

}  // namespace
}  // namespace palace::eval
