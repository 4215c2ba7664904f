#include "palace/camera/model_io.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace palace::camera {
namespace {

std::string SharedCahvor(const std::string& name) {
  return std::string(PALACE_SHARED_DATA_DIR) + "/cahvor/" + name;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("palace_model_io_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

constexpr const char* kCahvor = R"(# a comment
Dimensions = 640 480
Model = CAHVOR = perspective, distortion
C = 0.1 0.2 0.3
A = 0 0 1
H = 500 0 320
V = 0 500 240
O = 0 0 1
R = 0.001 -0.2 0.05
Hs = 500
)";

TEST(ModelIo, ParsesJplTextWithExtraLines) {
  auto m = ParseJplText(kCahvor, "test");
  ASSERT_TRUE(m) << m.error().message;
  ASSERT_TRUE(std::holds_alternative<CahvorModel>(*m));
  const auto& c = std::get<CahvorModel>(*m);
  EXPECT_EQ(c.size(), (ImageSize{640, 480}));
  EXPECT_EQ(c.R(), Eigen::Vector3d(0.001, -0.2, 0.05));
  EXPECT_EQ(c.C(), Eigen::Vector3d(0.1, 0.2, 0.3));
}

struct BadText {
  const char* text;
  const char* expected_in_message;
};

class ModelIoBadJpl : public ::testing::TestWithParam<BadText> {};

TEST_P(ModelIoBadJpl, GivesAClearError) {
  auto m = ParseJplText(GetParam().text, "bad.cahvor");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find(GetParam().expected_in_message), std::string::npos)
      << m.error().message;
  EXPECT_NE(m.error().message.find("bad.cahvor"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ModelIoBadJpl,
    ::testing::Values(
        BadText{"C = 0 0 0\nA = 0 0 1\nH = 1 0 0\n", "missing 'V"},
        BadText{"C = 0 0\nA = 0 0 1\nH = 1 0 0\nV = 0 1 0\n", "line 1: 'C' needs 3"},
        BadText{"C = 0 0 x\nA = 0 0 1\nH = 1 0 0\nV = 0 1 0\n", "'C' needs 3"},
        BadText{"C = 0 0 nan\nA = 0 0 1\nH = 1 0 0\nV = 0 1 0\n", "finite"},
        BadText{"C = 0 0 0\nC = 0 0 0\nA = 0 0 1\nH = 1 0 0\nV = 0 1 0\n", "given twice"},
        BadText{"C = 0 0 0\nA = 0 0 1\nH = 1 0 0\nV = 0 1 0\nO = 0 0 1\n", "both 'O' and 'R'"},
        BadText{"C = 0 0 0\nA = 0 0 1\nH = 1 0 0\nV = 0 1 0\nO = 0 0 1\nR = 0 0 0\nE = 0 0 0\n",
                "CAHVORE"},
        BadText{"C = 0 0 0\nA = 0 0 2\nH = 1 0 0\nV = 0 1 0\n", "unit vector"},
        BadText{"C = 0 0 0\nA = 0 0 1\nH = 1 0 0\nV = 2 0 0\n", "linearly dependent"},
        BadText{"Dimensions = 640\nC = 0 0 0\nA = 0 0 1\nH = 1 0 0\nV = 0 1 0\n",
                "'Dimensions' needs 2"},
        BadText{"", "missing 'C"}));

TEST(ModelIo, JplAndYamlRoundTripExactly) {
  auto m = ParseJplText(kCahvor, "test");
  ASSERT_TRUE(m);
  for (const char* ext : {".cahvor", ".yaml"}) {
    const std::string path = TempPath(std::string("rt") + ext);
    ASSERT_TRUE(WriteCameraModel(*m, path));
    auto back = ReadCameraModel(path);
    ASSERT_TRUE(back) << back.error().message;
    const auto& a = std::get<CahvorModel>(*m);
    const auto& b = std::get<CahvorModel>(*back);
    EXPECT_LT((a.H() - b.H()).norm(), 1e-9) << ext;
    EXPECT_LT((a.R() - b.R()).norm(), 1e-12) << ext;
    EXPECT_EQ(a.size(), b.size());
    std::remove(path.c_str());
  }
}

TEST(ModelIo, TsaiYamlRoundTripAndStrictKeys) {
  TsaiModel t;
  t.fx_px = 530;
  t.fy_px = 531;
  t.cx_px = 320;
  t.cy_px = 240;
  t.kappa = -0.2;
  t.T_camera_from_world.t = {0.1, 0, 0};
  t.size = {640, 480};
  const std::string yaml = ToYaml(t);
  auto back = ParseYaml(yaml, "t.yaml");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(std::get<TsaiModel>(*back).kappa, -0.2);
  auto bad = ParseYaml(yaml + "focal: 3\n", "t.yaml");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("unknown key 'focal'"), std::string::npos);
  auto wrong_type = ParseYaml("model: TSAI\nfx_px: abc\n", "t.yaml");
  ASSERT_FALSE(wrong_type);
  EXPECT_NE(wrong_type.error().message.find("fx_px"), std::string::npos);
  auto unknown_model = ParseYaml("model: FISHEYE\n", "t.yaml");
  ASSERT_FALSE(unknown_model);
  EXPECT_NE(unknown_model.error().message.find("FISHEYE"), std::string::npos);
  EXPECT_FALSE(ParseYaml("[1, 2", "t.yaml"));
}

TEST(ModelIo, TsaiHasNoJplTextForm) {
  TsaiModel t;
  t.fx_px = t.fy_px = 500;
  EXPECT_FALSE(ToJplText(t));
}

TEST(ModelIo, MissingFileAndUnknownExtension) {
  auto m = ReadCameraModel("/nonexistent/left.cahvor");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, ErrorCode::kIoError);
  EXPECT_NE(m.error().message.find("/nonexistent/left.cahvor"), std::string::npos);
  EXPECT_FALSE(WriteCameraModel(CahvModel(), TempPath("x.png")));
}

TEST(SharedDataModelIo, ReadsMrcalCahvFiles) {
  for (const char* name :
       {"mrcal_figueroa_splined-0.scale0.6.cahvor", "mrcal_figueroa_splined-1.scale0.6.cahvor"}) {
    auto m = ReadCameraModel(SharedCahvor(name));
    ASSERT_TRUE(m) << m.error().message;
    ASSERT_TRUE(std::holds_alternative<CahvModel>(*m)) << name;
    const auto& c = std::get<CahvModel>(*m);
    EXPECT_EQ(c.size(), (ImageSize{6016, 4016}));
    // The file's own Hs/Hc lines must agree with the values recomputed from H and V.
    EXPECT_NEAR(c.Internals().hs_px, 1211.374926, 1e-4);
  }
  auto right = ReadCameraModel(SharedCahvor("mrcal_figueroa_splined-1.scale0.6.cahvor"));
  ASSERT_TRUE(right);
  EXPECT_NEAR(std::get<CahvModel>(*right).C().norm(), 2.13, 0.01);  // the stereo baseline
}

TEST(SharedDataModelIo, ReadsVisionWorkbenchCahvorWithACommentLine) {
  auto m = ReadCameraModel(SharedCahvor("visionworkbench_test_cahvor.txt"));
  ASSERT_TRUE(m) << m.error().message;
  const auto& c = std::get<CahvorModel>(*m);
  EXPECT_LT((c.A() - Eigen::Vector3d(1, 2, 3).normalized()).norm(), 1e-6);
  EXPECT_LT((c.O() - Eigen::Vector3d(2, 3, 4).normalized()).norm(), 1e-6);
  EXPECT_EQ(c.R(), Eigen::Vector3d(1, -1, 1));
  EXPECT_FALSE(c.size().known());
}

}  // namespace
}  // namespace palace::camera
