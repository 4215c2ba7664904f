#include "palace/eval/outcome.hpp"

namespace palace::eval {

const char* OutcomeName(Outcome outcome) {
  switch (outcome) {
    case Outcome::kSuccess:
      return "success";
    case Outcome::kFalsePositive:
      return "false_positive";
    case Outcome::kFalseNegative:
      return "false_negative";
    case Outcome::kError:
      return "error";
  }
  return "error";
}

Expected<Outcome> ParseOutcome(const std::string& name) {
  for (Outcome o :
       {Outcome::kSuccess, Outcome::kFalsePositive, Outcome::kFalseNegative, Outcome::kError})
    if (name == OutcomeName(o)) return o;
  return MakeError(ErrorCode::kInvalidArgument, "outcome: unknown value '" + name + "'");
}

}  // namespace palace::eval
