#include "palace/eval/outcome.hpp"

#include <gtest/gtest.h>

namespace palace::eval {
namespace {

TEST(Outcome, NamesAreTheRecordsAndParseBack) {
  // These strings are in every trials.jsonl and summary.json written: a contract.
  EXPECT_STREQ(OutcomeName(Outcome::kSuccess), "success");
  EXPECT_STREQ(OutcomeName(Outcome::kFalsePositive), "false_positive");
  EXPECT_STREQ(OutcomeName(Outcome::kFalseNegative), "false_negative");
  EXPECT_STREQ(OutcomeName(Outcome::kError), "error");
  for (Outcome o :
       {Outcome::kSuccess, Outcome::kFalsePositive, Outcome::kFalseNegative, Outcome::kError}) {
    auto parsed = ParseOutcome(OutcomeName(o));
    ASSERT_TRUE(parsed) << OutcomeName(o);
    EXPECT_EQ(*parsed, o);
  }
}

TEST(Outcome, AnUnknownNameIsNamed) {
  auto parsed = ParseOutcome("maybe");
  ASSERT_FALSE(parsed);
  EXPECT_EQ(parsed.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(parsed.error().message.find("'maybe'"), std::string::npos);
}

}  // namespace
}  // namespace palace::eval
