// Shared by the libFuzzer targets (docs/fuzzing.md): every *_fuzz.cpp defines
// LLVMFuzzerTestOneInput, linked either with libFuzzer's main (PALACE_FUZZ) or with
// fuzz_replay_main.cpp, which runs it on files (the normal build's regression tests).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace palace::fuzz {

inline std::string AsText(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A broken invariant: a finding for the fuzzer (abort), with what broke.
[[noreturn]] inline void Violated(const char* what) {
  std::fprintf(stderr, "fuzz invariant violated: %s\n", what);
  std::abort();
}
#define PALACE_FUZZ_CHECK(cond) \
  ((cond) ? static_cast<void>(0) : ::palace::fuzz::Violated(#cond " (" __FILE__ ")"))

}  // namespace palace::fuzz
