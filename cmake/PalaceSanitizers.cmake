# PALACE_SANITIZERS=address,undefined builds everything (tests included) instrumented.
# PALACE_FUZZ (test/fuzz, libFuzzer) needs Clang and implies address,undefined; every target is
# also compiled with libFuzzer's coverage instrumentation, and the fuzz executables link its
# main with -fsanitize=fuzzer.
if(PALACE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PALACE_FUZZ needs Clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
      "configure with CC=clang CXX=clang++ (Debian: clang libclang-rt-14-dev), or use "
      "scripts/fuzz.sh")
  endif()
  if(NOT PALACE_SANITIZERS)
    set(PALACE_SANITIZERS address,undefined)
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  message(STATUS "palace: libFuzzer targets (test/fuzz)")
endif()
if(PALACE_SANITIZERS)
  string(REPLACE "," ";" _palace_sanitizer_list "${PALACE_SANITIZERS}")
  foreach(_s IN LISTS _palace_sanitizer_list)
    if(NOT _s MATCHES "^(address|undefined|thread|leak)$")
      message(FATAL_ERROR "PALACE_SANITIZERS: unknown sanitizer '${_s}' "
        "(expected a comma-separated list of address, undefined, thread, leak)")
    endif()
  endforeach()
  set(_palace_san_flags -fsanitize=${PALACE_SANITIZERS} -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  add_compile_options(${_palace_san_flags})
  add_link_options(${_palace_san_flags})
  message(STATUS "palace: sanitizers ${PALACE_SANITIZERS}")
endif()
