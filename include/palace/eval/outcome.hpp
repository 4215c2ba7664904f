// The outcome of a trial, judged against the renderer's truth (docs/campaign.md, "Outcomes").
// The names are what trials.jsonl and summary.json carry: a contract with every record written.
#pragma once

#include <string>

#include "palace/core/expected.hpp"

namespace palace::eval {

enum class Outcome { kSuccess, kFalsePositive, kFalseNegative, kError };

// "success", "false_positive", "false_negative", "error".
const char* OutcomeName(Outcome outcome);
// The inverse of OutcomeName; an unknown name is kInvalidArgument, naming it.
Expected<Outcome> ParseOutcome(const std::string& name);

}  // namespace palace::eval
