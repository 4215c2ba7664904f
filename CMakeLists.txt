cmake_minimum_required(VERSION 3.25)
project(palace VERSION 0.1.0 LANGUAGES C CXX
  DESCRIPTION "Precision autonomous landing by vision: calibration, stereo, SLAD, tracking, MPE")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PALACE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PALACE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(PALACE_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" ON)
option(PALACE_PORTABLE_SIMD
  "Build the stereo and tracker kernels' portable code only, as on non-x86 CPUs (x86-64 otherwise adds AVX2 and AVX-512 builds chosen at run time)"
  OFF)
set(PALACE_SANITIZERS "" CACHE STRING
  "Comma-separated sanitizers to build with, e.g. address,undefined (empty = none)")
option(PALACE_FUZZ
  "Build the libFuzzer targets of test/fuzz (Clang only; adds address,undefined sanitizers)" OFF)

include(GNUInstallDirs)
# The bundled data (data/worlds), installed here; palace::core's DataDir() finds it from the
# running executable's folder.
set(PALACE_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/palace)
include(cmake/PalaceWarnings.cmake)
include(cmake/PalaceSanitizers.cmake)
include(cmake/PalaceSysroot.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(Ceres 2.1 REQUIRED)
palace_reroot_link_libraries(Ceres::ceres)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# libcrypto's HMAC-SHA256 for signed operator commands (palace::mission, command_auth).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# LCM 1.3.1 (Debian liblcm-dev) has no CMake config: pkg-config, and lcm-gen for the types.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET GLOBAL lcm)
find_program(LCM_GEN lcm-gen REQUIRED)

# Every palace library: target palace_lib_<name> (tools own the palace_<name> names), used and
# exported as palace::<name>, built as libpalace_<name>.
function(palace_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target palace_lib_${name})
  add_library(${target} ${ARG_SOURCES})
  add_library(palace::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME palace_${name}
    POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  # For palace::palace, which links every library.
  set_property(GLOBAL APPEND PROPERTY PALACE_LIBRARIES palace::${name})
  palace_set_warnings(${target})
  install(TARGETS ${target} EXPORT palaceTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

# Every palace command-line tool.
function(palace_add_tool name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  # Every tool answers --version with the sources it was built from (tools/build_info.hpp).
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} palace_tools_build_info)
  palace_set_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

add_subdirectory(lcmtypes)
add_subdirectory(src)
add_subdirectory(sim)
# palace::eval judges against the simulator's truth, so it comes after sim/; it lives in src/
# beside the other libraries but is not added by src/CMakeLists.txt, whose libraries are the
# flight code's and come before the simulator (lcmtypes/ and src/bus/ are needed by sim/bus/).
add_subdirectory(src/eval)
add_subdirectory(tools)

# palace::palace: every library (each palace_add_library, and palace::msgs of lcmtypes/), for
# find_package(palace) users; test/package links it alone and calls each.
add_library(palace_palace INTERFACE)
add_library(palace::palace ALIAS palace_palace)
set_target_properties(palace_palace PROPERTIES EXPORT_NAME palace)
get_property(_palace_libraries GLOBAL PROPERTY PALACE_LIBRARIES)
target_link_libraries(palace_palace INTERFACE ${_palace_libraries})
install(TARGETS palace_palace EXPORT palaceTargets)

install(DIRECTORY include/palace DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The worlds on photographic ground (*_aero*.yaml) read ../shared/data in place from the source
# tree (its data is not palace's to ship): they are not installed.
install(DIRECTORY data/worlds data/missions DESTINATION ${PALACE_INSTALL_DATADIR}
  PATTERN "*_aero*.yaml" EXCLUDE)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/palaceConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/palaceConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/palace PATH_VARS PALACE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/palaceConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(EXPORT palaceTargets NAMESPACE palace:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/palace)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/palaceConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/palaceConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/palace)

if(PALACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
if(PALACE_BUILD_BENCHMARKS)
  add_subdirectory(tools/bench)
endif()
# The libFuzzer targets (PALACE_FUZZ), or, in the normal build, their replay of the committed
# seeds and crash regressions (docs/fuzzing.md).
if(PALACE_FUZZ OR PALACE_BUILD_TESTS)
  add_subdirectory(test/fuzz)
endif()
