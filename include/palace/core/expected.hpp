// Errors as values: palace::Error, palace::Expected<T> and palace::Status.
//
// Library code never throws across its API and never calls exit(): a function that can fail
// returns Expected<T> (a value or an Error) or Status (success or an Error). Tools turn errors
// into messages and exit codes. This mirrors C++23 std::expected closely enough that the
// switch will be mechanical once the toolchain has it.
#pragma once

#include <cassert>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

namespace palace {

// What went wrong, coarsely, so that callers can branch without parsing messages.
enum class ErrorCode {
  kInvalidArgument,     // a value the caller passed is out of its domain (NaN, negative size, ...)
  kNotFound,            // a file, board or feature that should be there is not
  kParseError,          // a file or string is malformed; the message names the line or field
  kIoError,             // a read or write failed at the operating-system level
  kNumericalFailure,    // an iteration did not converge or a system is singular
  kUnsupported,         // a valid input that this implementation does not handle
  kInsufficientData,    // too few observations for a well-posed estimate
  kFailedPrecondition,  // the environment is not as the call requires (network, state)
  kTimeout,             // a bounded wait ran out (a lock-step client that did not answer)
};

// Short lower-case name of an error code, for messages and JSON.
const char* ToString(ErrorCode code);

// An error: a code plus a message that names the input and what is wrong with it.
struct Error {
  ErrorCode code;
  std::string message;

  // Prefixes context ("reading left.cahvor: ") and returns the error, for propagation.
  Error WithContext(const std::string& context) const& { return {code, context + ": " + message}; }
  Error WithContext(const std::string& context) && {
    return {code, context + ": " + std::move(message)};
  }
};

// Wraps an Error so that it converts into any Expected<T> or Status.
struct Unexpected {
  Error error;
};

inline Unexpected MakeError(ErrorCode code, std::string message) {
  return Unexpected{Error{code, std::move(message)}};
}

// A value of type T, or an Error.
template <typename T>
class [[nodiscard]] Expected {
 public:
  static_assert(!std::is_same_v<T, Error>, "Expected<Error> is ambiguous");

  Expected(const T& value) : m_state(std::in_place_index<0>, value) {}        // NOLINT
  Expected(T&& value) : m_state(std::in_place_index<0>, std::move(value)) {}  // NOLINT
  Expected(Unexpected unexpected)                                             // NOLINT
      : m_state(std::in_place_index<1>, std::move(unexpected.error)) {}
  Expected(Error error) : m_state(std::in_place_index<1>, std::move(error)) {}  // NOLINT

  bool has_value() const { return m_state.index() == 0; }
  explicit operator bool() const { return has_value(); }

  // Precondition: has_value(). Checked by assert in debug builds.
  T& value() & {
    assert(has_value());
    return std::get<0>(m_state);
  }
  const T& value() const& {
    assert(has_value());
    return std::get<0>(m_state);
  }
  T&& value() && {
    assert(has_value());
    return std::get<0>(std::move(m_state));
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  // Precondition: !has_value().
  const Error& error() const {
    assert(!has_value());
    return std::get<1>(m_state);
  }

 private:
  std::variant<T, Error> m_state;
};

// Success, or an Error.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Unexpected unexpected) : m_ok(false), m_error(std::move(unexpected.error)) {}  // NOLINT
  Status(Error error) : m_ok(false), m_error(std::move(error)) {}                       // NOLINT

  static Status Ok() { return Status(); }
  bool ok() const { return m_ok; }
  explicit operator bool() const { return m_ok; }
  // Precondition: !ok().
  const Error& error() const {
    assert(!m_ok);
    return m_error;
  }

 private:
  bool m_ok = true;
  Error m_error{ErrorCode::kInvalidArgument, ""};
};

}  // namespace palace

// Returns the error of an Expected/Status expression from the enclosing function.
#define PALACE_RETURN_IF_ERROR(expr)                    \
  do {                                                  \
    auto&& palace_status_ = (expr);                     \
    if (!palace_status_) return palace_status_.error(); \
  } while (false)
