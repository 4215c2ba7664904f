#include "palace/sim/object_ids.hpp"

#include <gtest/gtest.h>

namespace palace::sim {
namespace {

TEST(ObjectIds, AreDenseInFileOrder) {
  World w;
  w.lines.resize(2);
  w.low_texture.resize(1);
  w.cars.resize(3);
  w.boxes.resize(2);
  w.ramps.resize(1);
  EXPECT_EQ(ObjectCount(w), 1 + 2 + 1 + 3 + 2 + 1);
  EXPECT_EQ(FirstObjectId(w, ObjectKind::kGround), 0);
  EXPECT_EQ(FirstObjectId(w, ObjectKind::kLine), 1);
  EXPECT_EQ(FirstObjectId(w, ObjectKind::kLowTexture), 3);
  EXPECT_EQ(FirstObjectId(w, ObjectKind::kCurb), 4);  // none: the next id
  EXPECT_EQ(FirstObjectId(w, ObjectKind::kCar), 4);
  EXPECT_EQ(FirstObjectId(w, ObjectKind::kBox), 7);
  const ObjectRef car = DescribeObject(w, 6);
  EXPECT_EQ(car.kind, ObjectKind::kCar);
  EXPECT_EQ(car.index, 2);
  EXPECT_EQ(DescribeObject(w, 9).kind, ObjectKind::kRamp);
  EXPECT_EQ(DescribeObject(w, 10).kind, ObjectKind::kNone);
  EXPECT_EQ(DescribeObject(w, kNoObject).kind, ObjectKind::kNone);
  EXPECT_STREQ(ObjectKindName(DescribeObject(w, 0).kind), "ground");
  EXPECT_TRUE(IsRaised(ObjectKind::kBox));
  EXPECT_FALSE(IsRaised(ObjectKind::kLine));
}

}  // namespace
}  // namespace palace::sim
