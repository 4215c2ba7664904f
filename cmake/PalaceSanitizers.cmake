# PALACE_SANITIZERS=address,undefined builds everything (tests included) instrumented.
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
