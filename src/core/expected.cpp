#include "palace/core/expected.hpp"

namespace palace {

const char* ToString(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return "invalid argument";
    case ErrorCode::kNotFound:
      return "not found";
    case ErrorCode::kParseError:
      return "parse error";
    case ErrorCode::kIoError:
      return "i/o error";
    case ErrorCode::kNumericalFailure:
      return "numerical failure";
    case ErrorCode::kUnsupported:
      return "unsupported";
    case ErrorCode::kFailedPrecondition:
      return "failed precondition";
    case ErrorCode::kTimeout:
      return "timeout";
    case ErrorCode::kInsufficientData:
      return "insufficient data";
  }
  return "unknown error";
}

}  // namespace palace
