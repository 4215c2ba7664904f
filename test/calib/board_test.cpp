#include "palace/calib/board.hpp"

#include <gtest/gtest.h>

#include <string>

namespace palace::calib {
namespace {

TEST(ParseBoardSpec, DotGrid) {
  const Expected<BoardSpec> spec = ParseBoardSpec("dots:10x7:0.05");
  ASSERT_TRUE(spec) << spec.error().message;
  EXPECT_EQ(spec->type, BoardType::kDots);
  EXPECT_EQ(spec->cols, 10);
  EXPECT_EQ(spec->rows, 7);
  EXPECT_DOUBLE_EQ(spec->spacing_m, 0.05);
  EXPECT_DOUBLE_EQ(spec->dot_diameter_ratio, BoardSpec{}.dot_diameter_ratio);
  EXPECT_EQ(spec->feature_count(), 70);
}

TEST(ParseBoardSpec, Chessboard) {
  const Expected<BoardSpec> spec = ParseBoardSpec("chess:9x6:0.025");
  ASSERT_TRUE(spec) << spec.error().message;
  EXPECT_EQ(spec->type, BoardType::kChessboard);
  EXPECT_EQ(spec->cols, 9);
  EXPECT_EQ(spec->rows, 6);
  EXPECT_DOUBLE_EQ(spec->spacing_m, 0.025);
}

TEST(ParseBoardSpec, DotDiameterGivesRatio) {
  const Expected<BoardSpec> spec = ParseBoardSpec("dots:4x11:0.02:0.01");
  ASSERT_TRUE(spec) << spec.error().message;
  EXPECT_EQ(spec->cols, 4);
  EXPECT_EQ(spec->rows, 11);
  EXPECT_DOUBLE_EQ(spec->dot_diameter_ratio, 0.5);
}

TEST(ParseBoardSpec, SmallestBoards) {
  EXPECT_TRUE(ParseBoardSpec("dots:2x2:1"));
  EXPECT_TRUE(ParseBoardSpec("chess:3x3:1e-2"));
}

TEST(ParseBoardSpec, MessageNamesTheBadField) {
  const Expected<BoardSpec> spec = ParseBoardSpec("dots:10:0.05");
  ASSERT_FALSE(spec);
  EXPECT_EQ(spec.error().code, ErrorCode::kParseError);
  EXPECT_EQ(spec.error().message, "board spec \"dots:10:0.05\": expected COLSxROWS in field 2");
}

struct BadSpec {
  const char* text;
  ErrorCode code;
  const char* message_part;  // must appear in the message
};

// A plain table rather than a value-parameterised test: ctest names stay readable.
TEST(ParseBoardSpec, RejectsBadSpecsWithCodeAndReason) {
  const BadSpec bad_specs[] = {
      BadSpec{"", ErrorCode::kParseError, "got 1 field"},
      BadSpec{"dots", ErrorCode::kParseError, "got 1 field"},
      BadSpec{"dots:10x7", ErrorCode::kParseError, "got 2 field"},
      BadSpec{"dots:10x7:0.05:0.02:1", ErrorCode::kParseError, "got 5 field"},
      BadSpec{"circles:10x7:0.05", ErrorCode::kParseError, "field 1"},
      BadSpec{"Dots:10x7:0.05", ErrorCode::kParseError, "field 1"},
      BadSpec{"dots:10x7x3:0.05", ErrorCode::kParseError, "field 2"},
      BadSpec{"dots:10*7:0.05", ErrorCode::kParseError, "field 2"},
      BadSpec{"dots:x7:0.05", ErrorCode::kParseError, "field 2"},
      BadSpec{"dots:10x7a:0.05", ErrorCode::kParseError, "field 2"},
      BadSpec{"dots:1x7:0.05", ErrorCode::kInvalidArgument, "at least 2x2"},
      BadSpec{"dots:10x-7:0.05", ErrorCode::kInvalidArgument, "at least 2x2"},
      BadSpec{"dots:10x0:0.05", ErrorCode::kInvalidArgument, "at least 2x2"},
      BadSpec{"chess:2x6:0.025", ErrorCode::kInvalidArgument, "at least 3x3"},
      BadSpec{"chess:9x2:0.025", ErrorCode::kInvalidArgument, "at least 3x3"},
      BadSpec{"dots:10x70000:0.05", ErrorCode::kInvalidArgument, "at most"},
      BadSpec{"dots:10x7:", ErrorCode::kParseError, "field 3"},
      BadSpec{"dots:10x7:abc", ErrorCode::kParseError, "field 3"},
      BadSpec{"dots:10x7:0.05m", ErrorCode::kParseError, "field 3"},
      BadSpec{"dots:10x7:0", ErrorCode::kInvalidArgument, "field 3"},
      BadSpec{"dots:10x7:-0.05", ErrorCode::kInvalidArgument, "field 3"},
      BadSpec{"dots:10x7:nan", ErrorCode::kInvalidArgument, "field 3"},
      BadSpec{"dots:10x7:inf", ErrorCode::kInvalidArgument, "field 3"},
      BadSpec{"dots:10x7:0.05:x", ErrorCode::kParseError, "field 4"},
      BadSpec{"dots:10x7:0.05:0", ErrorCode::kInvalidArgument, "field 4"},
      BadSpec{"dots:10x7:0.05:nan", ErrorCode::kInvalidArgument, "field 4"},
      BadSpec{"dots:10x7:0.05:0.05", ErrorCode::kInvalidArgument, "smaller than the spacing"},
      BadSpec{"dots:10x7:0.05:0.06", ErrorCode::kInvalidArgument, "smaller than the spacing"},
      BadSpec{"chess:9x6:0.025:0.01", ErrorCode::kParseError, "dots boards only"}};
  for (const BadSpec& bad : bad_specs) {
    SCOPED_TRACE(bad.text);
    const Expected<BoardSpec> spec = ParseBoardSpec(bad.text);
    ASSERT_FALSE(spec);
    EXPECT_EQ(spec.error().code, bad.code) << spec.error().message;
    EXPECT_NE(spec.error().message.find(bad.message_part), std::string::npos)
        << spec.error().message;
    EXPECT_NE(spec.error().message.find(std::string("\"") + bad.text + "\""), std::string::npos)
        << spec.error().message;
  }
}

TEST(BoardSpecToString, ShortFormForDefaultDiameter) {
  BoardSpec spec;
  spec.type = BoardType::kDots;
  spec.cols = 10;
  spec.rows = 7;
  spec.spacing_m = 0.05;
  EXPECT_EQ(ToString(spec), "dots:10x7:0.05");
  spec.type = BoardType::kChessboard;
  spec.cols = 9;
  spec.rows = 6;
  spec.spacing_m = 0.025;
  EXPECT_EQ(ToString(spec), "chess:9x6:0.025");
}

TEST(BoardSpecToString, RoundTrips) {
  for (const char* text : {"dots:10x7:0.05", "chess:9x6:0.025", "dots:4x11:0.02:0.01",
                           "dots:3x5:0.0333:0.0111", "chess:12x8:0.1"}) {
    const Expected<BoardSpec> spec = ParseBoardSpec(text);
    ASSERT_TRUE(spec) << text << ": " << spec.error().message;
    const Expected<BoardSpec> again = ParseBoardSpec(ToString(*spec));
    ASSERT_TRUE(again) << ToString(*spec) << ": " << again.error().message;
    EXPECT_EQ(again->type, spec->type);
    EXPECT_EQ(again->cols, spec->cols);
    EXPECT_EQ(again->rows, spec->rows);
    EXPECT_DOUBLE_EQ(again->spacing_m, spec->spacing_m);
    EXPECT_NEAR(again->dot_diameter_ratio, spec->dot_diameter_ratio, 1e-12) << text;
  }
  EXPECT_EQ(ToString(*ParseBoardSpec("dots:4x11:0.02:0.01")), "dots:4x11:0.02:0.01");
}

TEST(BoardPoints, RowMajorOnTheBoardPlane) {
  const BoardSpec spec = *ParseBoardSpec("dots:4x3:0.05");
  const std::vector<Eigen::Vector3d> points = BoardPoints(spec);
  ASSERT_EQ(points.size(), 12u);
  EXPECT_EQ(points[0], Eigen::Vector3d(0.0, 0.0, 0.0));
  EXPECT_NEAR((points[1] - Eigen::Vector3d(0.05, 0.0, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((points[3] - Eigen::Vector3d(0.15, 0.0, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((points[4] - Eigen::Vector3d(0.0, 0.05, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((points[11] - Eigen::Vector3d(0.15, 0.1, 0.0)).norm(), 0.0, 1e-15);
  for (int i = 0; i < 12; ++i) {
    EXPECT_NEAR(points[static_cast<std::size_t>(i)].x(), (i % 4) * 0.05, 1e-15);
    EXPECT_NEAR(points[static_cast<std::size_t>(i)].y(), (i / 4) * 0.05, 1e-15);
    EXPECT_EQ(points[static_cast<std::size_t>(i)].z(), 0.0);
  }
}

TEST(BoardPoints, EmptyForAnEmptySpec) {
  EXPECT_TRUE(BoardPoints(BoardSpec{}).empty());
}

}  // namespace
}  // namespace palace::calib
