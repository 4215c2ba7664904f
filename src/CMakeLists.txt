# One library per component. Sources are every .cpp of the component's folder(s).
file(GLOB PALACE_CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp camera/*.cpp)
palace_add_library(core
  SOURCES ${PALACE_CORE_SOURCES}
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)
# DataDir() (palace/core/data_dir.hpp) finds the data relative to the running executable, so a
# moved install prefix keeps working: the path from the programs' folder to the data's is
# compiled in, not the prefix. The build and source folders are too, for the fallback to the
# source tree's data/ that only executables inside this build tree take.
cmake_path(ABSOLUTE_PATH PALACE_INSTALL_DATADIR BASE_DIRECTORY ${CMAKE_INSTALL_PREFIX}
  OUTPUT_VARIABLE _palace_full_datadir)
file(RELATIVE_PATH _palace_bin_to_data ${CMAKE_INSTALL_FULL_BINDIR} ${_palace_full_datadir})
set_source_files_properties(core/data_dir.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
set_property(SOURCE core/data_dir.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  PALACE_BIN_TO_DATA_DIR="${_palace_bin_to_data}"
  PALACE_BUILD_TREE_DIR="${PROJECT_BINARY_DIR}"
  PALACE_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

# Image files, read within palace's size limits and with every decoder error named.
file(GLOB PALACE_IO_SOURCES CONFIGURE_DEPENDS io/*.cpp)
palace_add_library(io
  SOURCES ${PALACE_IO_SOURCES}
  PUBLIC_DEPS palace::core opencv_core
  PRIVATE_DEPS opencv_imgcodecs)

file(GLOB PALACE_CALIB_SOURCES CONFIGURE_DEPENDS calib/*.cpp)
palace_add_library(calib
  SOURCES ${PALACE_CALIB_SOURCES}
  PUBLIC_DEPS palace::core opencv_core opencv_imgproc
  PRIVATE_DEPS palace::io Ceres::ceres opencv_calib3d opencv_imgcodecs nlohmann_json::nlohmann_json)

file(GLOB PALACE_STEREO_SOURCES CONFIGURE_DEPENDS stereo/*.cpp)
palace_add_library(stereo
  SOURCES ${PALACE_STEREO_SOURCES}
  PUBLIC_DEPS palace::core opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_calib3d Threads::Threads)
if(PALACE_PORTABLE_SIMD)
  target_compile_definitions(palace_lib_stereo PRIVATE PALACE_PORTABLE_SIMD)
endif()

file(GLOB PALACE_SLAD_SOURCES CONFIGURE_DEPENDS slad/*.cpp)
palace_add_library(slad
  SOURCES ${PALACE_SLAD_SOURCES}
  PUBLIC_DEPS palace::core opencv_core
  PRIVATE_DEPS opencv_imgproc)

# Monocular position estimate and time synchronisation (thesis §2.3, §3.4): core only, so the
# flight code never links the simulator.
file(GLOB PALACE_MPE_SOURCES CONFIGURE_DEPENDS mpe/*.cpp)
palace_add_library(mpe
  SOURCES ${PALACE_MPE_SOURCES}
  PUBLIC_DEPS palace::core)

# Hardware drivers' logic, pure and testable without hardware: the laser rangefinder's protocol
# and serial port, the cameras' clock mapping, stereo pairing, frame validation (a fuzz
# target), V4L2 bookkeeping and the ground stream's policy (docs/drivers.md).
file(GLOB PALACE_DRIVERS_SOURCES CONFIGURE_DEPENDS drivers/*.cpp)
palace_add_library(drivers
  SOURCES ${PALACE_DRIVERS_SOURCES}
  PUBLIC_DEPS palace::core)
# The cameras' device I/O (Aravis for GigE Vision / USB3 Vision, V4L2): a library of its own so
# that palace::drivers and what links it (the unit tests, the fuzzers) need no camera library
# and no GLib. Aravis is private (no Aravis type in palace's headers); the installed package
# finds it again for the static library's link (cmake/palaceConfig.cmake.in), as it does LCM.
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET GLOBAL aravis-0.8)
file(GLOB PALACE_CAMERA_IO_SOURCES CONFIGURE_DEPENDS drivers/camera_io/*.cpp)
palace_add_library(camera_io
  SOURCES ${PALACE_CAMERA_IO_SOURCES}
  PUBLIC_DEPS palace::drivers
  PRIVATE_DEPS PkgConfig::ARAVIS)

# The feature tracker (thesis §2.2): Shi–Tomasi selection, NCC matching, template policies.
file(GLOB PALACE_TRACK_SOURCES CONFIGURE_DEPENDS track/*.cpp)
palace_add_library(track
  SOURCES ${PALACE_TRACK_SOURCES}
  PUBLIC_DEPS palace::core opencv_core)
if(PALACE_PORTABLE_SIMD)
  # The NCC correlation's AVX2 clone (src/stereo/simd_targets.hpp) is left out too.
  target_compile_definitions(palace_lib_track PRIVATE PALACE_PORTABLE_SIMD)
endif()
# Nothing in the tracker reads errno: without it GCC vectorises the NCC normalisation's sqrt.
target_compile_options(palace_lib_track PRIVATE -fno-math-errno)

# The LCM bus's shared pieces (lock-step protocol, image encoding, network check); after
# lcmtypes/ (palace::msgs), which the top-level CMakeLists adds first.
add_subdirectory(bus)
add_subdirectory(mission)
