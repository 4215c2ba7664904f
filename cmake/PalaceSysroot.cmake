# Cross builds against an arm64 (or other) root, CMAKE_SYSROOT: Debian's Ceres package names
# BLAS and LAPACK by the absolute paths of the machine it was built on
# (/usr/lib/aarch64-linux-gnu/liblapack.so), which CMake does not look for in the root; point
# such paths into it. A native build (no CMAKE_SYSROOT) is left as it is.
function(palace_reroot_link_libraries target)
  if(NOT CMAKE_SYSROOT OR NOT TARGET ${target})
    return()
  endif()
  get_target_property(libs ${target} INTERFACE_LINK_LIBRARIES)
  if(NOT libs)
    return()
  endif()
  set(rerooted "")
  foreach(lib IN LISTS libs)
    if(IS_ABSOLUTE "${lib}" AND NOT EXISTS "${lib}" AND EXISTS "${CMAKE_SYSROOT}${lib}")
      set(lib "${CMAKE_SYSROOT}${lib}")
    endif()
    list(APPEND rerooted "${lib}")
  endforeach()
  set_target_properties(${target} PROPERTIES INTERFACE_LINK_LIBRARIES "${rerooted}")
endfunction()
