find_package(GTest REQUIRED)
include(GoogleTest)

# Mesa's GL stack (loaded by palace::sim) keeps one-off allocations until exit; LeakSanitizer
# must not blame palace for them.
set(PALACE_TEST_ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
# GL_THREADS suites (the simulator's own tests, which keep Mesa's llvmpipe threads alive to the
# end: EGL displays are never terminated, sim/gl_context.cpp): LeakSanitizer's tracer crashed
# at exit reading those threads' thread-local storage when ctest ran them ("Tracer caught
# signal 11" after the test passed), so TLS is not scanned there. That only adds reports
# (glibc's per-thread dlerror state, suppressed in lsan.supp), never hides one.
set(PALACE_GL_TEST_ENVIRONMENT
  "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:use_tls=0")

set(PALACE_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
  "The shared real-data folder (../shared/data beside the checkout)")

# One GoogleTest executable per component: test/<component>/*_test.cpp.
#   palace_add_test_suite(<component> LABELS unit ... DEPS ... [WHOLE] [GL_THREADS])
# WHOLE: one ctest entry runs the whole executable, for suites whose tests share an expensive
# SetUpTestSuite (rendering) that a process per test would repeat.
function(palace_add_test_suite component)
  cmake_parse_arguments(ARG "WHOLE;GL_THREADS" "" "LABELS;DEPS" ${ARGN})
  set(environment "${PALACE_TEST_ENVIRONMENT}")
  if(ARG_GL_THREADS)
    set(environment "${PALACE_GL_TEST_ENVIRONMENT}")
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  set(exe palace_${component}_tests)
  add_executable(${exe} ${sources})
  target_link_libraries(${exe} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${exe} PRIVATE
    PALACE_SHARED_DATA_DIR="${PALACE_SHARED_DATA_DIR}"
    PALACE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    PALACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PALACE_TOOLS_DIR="$<TARGET_FILE_DIR:palace_cmod>")
  palace_set_warnings(${exe})
  if(ARG_WHOLE)
    add_test(NAME ${component} COMMAND ${exe})
    set_tests_properties(${component} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT 1200
      ENVIRONMENT "${environment}")
    return()
  endif()
  # Tests named SharedData* read ../shared/data: they run as one ctest entry per suite that
  # carries the shared-data label as well.
  gtest_discover_tests(${exe} TEST_FILTER "-SharedData*"
    PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "${environment}"
    DISCOVERY_TIMEOUT 60)
  set(has_shared_data FALSE)
  foreach(source ${sources})
    # (T[E]ST: the same regex, written so that it is not itself a test macro.)
    file(STRINGS ${source} hits REGEX "T[E]ST(_F)?\\(SharedData")
    if(hits)
      set(has_shared_data TRUE)
    endif()
  endforeach()
  if(has_shared_data)
    add_test(NAME ${component}.shared_data COMMAND ${exe} --gtest_filter=SharedData*)
    set_tests_properties(${component}.shared_data PROPERTIES LABELS "${ARG_LABELS};shared-data"
      FAIL_REGULAR_EXPRESSION "0 tests from 0 test suites ran")
  endif()
endfunction()

palace_add_test_suite(core LABELS unit DEPS palace::core)
palace_add_test_suite(camera LABELS unit DEPS palace::core)
palace_add_test_suite(io LABELS unit DEPS palace::io opencv_imgcodecs)
palace_add_test_suite(calib LABELS unit DEPS palace::calib opencv_imgcodecs)
palace_add_test_suite(tools LABELS integration
  DEPS palace::core palace::msgs opencv_imgcodecs opencv_core nlohmann_json::nlohmann_json)
palace_add_test_suite(sim LABELS unit GL_THREADS DEPS palace::sim opencv_core)
# Vehicle dynamics, wind, the CLAW stand-in and touchdown (no rendering).
palace_add_test_suite(vehicle LABELS unit DEPS palace::sim)
palace_add_test_suite(flight LABELS unit GL_THREADS DEPS palace::sim)
palace_add_test_suite(stereo LABELS unit
  DEPS palace::stereo palace::sim opencv_imgproc opencv_imgcodecs opencv_calib3d
       palace_heap_count)
# tools/: the Middlebury helpers shared with the bench; src/: the matcher's internal kernels.
target_include_directories(palace_stereo_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools
                                                       ${PROJECT_SOURCE_DIR}/src)
# Every stereo kernel's output digest, equal across the instruction-set builds this CPU runs;
# scripts/check-aarch64.sh compares it with an aarch64 build's under qemu.
add_executable(palace_stereo_kernel_digest stereo/kernel_digest.cpp)
target_link_libraries(palace_stereo_kernel_digest PRIVATE palace::stereo)
target_include_directories(palace_stereo_kernel_digest PRIVATE ${PROJECT_SOURCE_DIR}/src)
palace_set_warnings(palace_stereo_kernel_digest)
add_test(NAME stereo.kernel_digest COMMAND palace_stereo_kernel_digest)
set_tests_properties(stereo.kernel_digest PROPERTIES LABELS unit)
# x86-only code (intrinsics, target attributes, CPU checks) stays behind the guards of
# src/stereo/simd_targets.hpp, so that every other CPU builds the portable code.
add_test(NAME stereo.x86_code_is_guarded
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/stereo/x86_guard_check.cmake)
set_tests_properties(stereo.x86_code_is_guarded PROPERTIES LABELS unit)
palace_add_test_suite(slad LABELS unit DEPS palace::slad palace::sim opencv_imgproc palace_heap_count)
# The judging of landing answers against the truth (palace::eval): exact ray casts, no GL.
palace_add_test_suite(eval LABELS unit DEPS palace::eval palace::sim)
# MPE: palace::mpe alone is flight code; its tests take truth from the simulator's rig.
palace_add_test_suite(drivers LABELS unit DEPS palace::drivers)
# palace_rangefinder against a simulated laser on a pseudo-terminal pair: every malformed input
# class, stalls and a device reset, the published ranges read back with palace_log (~25 s).
add_test(NAME drivers.rangefinder_pty_check
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/rangefinder_pty_check.py
          --tools $<TARGET_FILE_DIR:palace_rangefinder>)
set_tests_properties(drivers.rangefinder_pty_check PROPERTIES LABELS "integration" TIMEOUT 300)
# palace_camera against two of Aravis's simulated GigE Vision cameras, a camera killed and
# restarted mid-run, inside a loopback-only network namespace (test/drivers/fake_gige_test.sh;
# needs root and aravis-tools).
add_test(NAME drivers.fake_gige_stereo
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/drivers/fake_gige_test.sh $<TARGET_FILE:palace_camera>
          ${CMAKE_CURRENT_BINARY_DIR}/fake_gige)
set_tests_properties(drivers.fake_gige_stereo PROPERTIES LABELS "integration" TIMEOUT 120)
palace_add_test_suite(mpe LABELS unit DEPS palace::mpe palace::sim palace_heap_count)

palace_add_test_suite(track LABELS unit DEPS palace::track opencv_imgproc opencv_imgcodecs
  palace_heap_count)
# tools/bench/track_sequences.hpp: the synthetic sequences shared with the bench.
target_include_directories(palace_track_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools)
palace_add_test_suite(regression LABELS regression DEPS palace::calib WHOLE)
# Rendered-scene regressions (renderer truth, stereo range): one ctest entry per test, so they
# run beside the calibration regression instead of after it.
palace_add_test_suite(regression_sim LABELS regression DEPS palace::sim palace::stereo)
# Rendered sequences through palace_track (tracker + MPE against truth): one ctest entry, the
# sequences rendered once in SetUpTestSuite.
palace_add_test_suite(regression_track LABELS regression WHOLE
  DEPS palace::core opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
add_dependencies(palace_regression_track_tests palace_trajectory palace_render palace_track)
add_dependencies(palace_tools_tests palace_cmod palace_calibrate palace_world palace_render
  palace_trajectory palace_stereo palace_slad palace_campaign palace_track palace_sim palace_fly
  palace_gcs palace_rangefinder palace_camera palace_log palace_mission)
# Every tool on hostile input (label hostile): lying headers, absurd sizes, NaN, directories.
# One ctest entry (WHOLE): gtest_discover_tests would drop the second label of a list.
palace_add_test_suite(hostile LABELS integration hostile WHOLE
  DEPS palace::core opencv_imgcodecs opencv_core)
add_dependencies(palace_hostile_tests palace_cmod palace_calibrate palace_calib_compare
  palace_render_board palace_world palace_render palace_trajectory palace_stereo palace_slad
  palace_campaign palace_track)
if(PALACE_BUILD_BENCHMARKS)
  # CliTest.EveryBenchAnswersVersion runs them (PALACE_TOOLS_DIR/bench/).
  target_compile_definitions(palace_tools_tests PRIVATE PALACE_BENCHMARKS_BUILT)
  add_dependencies(palace_tools_tests palace_bench_camera palace_bench_stereo palace_bench_slad
    palace_bench_render palace_bench_track palace_bench_image_transport palace_bench_sim)
endif()

# Oracle: palace's CAHVOR projection against mrcal's LENSMODEL_CAHVOR (Debian python3-mrcal,
# which needs Debian's own /usr/bin/python3).
find_program(PALACE_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT PALACE_DEBIAN_PYTHON)
  message(FATAL_ERROR "/usr/bin/python3 not found: run scripts/install-deps.sh")
endif()
add_test(NAME camera.mrcal_oracle
  COMMAND ${PALACE_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/camera/mrcal_oracle.py
          $<TARGET_FILE:palace_cmod> ${CMAKE_CURRENT_BINARY_DIR}/mrcal_oracle)
set_tests_properties(camera.mrcal_oracle PROPERTIES LABELS "integration;oracle" TIMEOUT 300)

# The installed CMake package works for a downstream project (find_package(palace)).
set(_palace_consumer_flags "")
if(PALACE_SANITIZERS)
  set(_palace_consumer_flags
    "-DCMAKE_CXX_FLAGS=-fsanitize=${PALACE_SANITIZERS}"
    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${PALACE_SANITIZERS}")
endif()
add_test(NAME package.install
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${CMAKE_CURRENT_BINARY_DIR}/package_prefix)
add_test(NAME package.find_package
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/package
          ${CMAKE_CURRENT_BINARY_DIR}/package_consumer
          --build-generator ${CMAKE_GENERATOR}
          --build-options -DCMAKE_PREFIX_PATH=${CMAKE_CURRENT_BINARY_DIR}/package_prefix ${_palace_consumer_flags}
          --test-command palace_consumer)
set_tests_properties(package.install PROPERTIES LABELS integration FIXTURES_SETUP palace_package)
# (The consumer renders with Mesa, so it takes the GL suites' LeakSanitizer settings.)
set_tests_properties(package.find_package PROPERTIES LABELS integration
  FIXTURES_REQUIRED palace_package TIMEOUT 300 ENVIRONMENT "${PALACE_GL_TEST_ENVIRONMENT}")
# The installed programs find their data relative to their own prefix: a copy of the install
# renders the bundled parking lot from the copy's share/palace.
add_test(NAME package.relocated_render
  COMMAND ${CMAKE_COMMAND} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/package_prefix
          -DMOVED=${CMAKE_CURRENT_BINARY_DIR}/package_moved -DBINDIR=${CMAKE_INSTALL_BINDIR}
          -DDATADIR=${PALACE_INSTALL_DATADIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/package/relocated_render.cmake)
set_tests_properties(package.relocated_render PROPERTIES LABELS integration
  FIXTURES_REQUIRED palace_package TIMEOUT 300 ENVIRONMENT "${PALACE_GL_TEST_ENVIRONMENT}")
include(tools_compare.cmake)

# LCM messages: every type round-trips through lcm::LCM on memq (unit).
palace_add_test_suite(msgs LABELS unit DEPS palace::msgs)
# palace_log on logs the tests write (lcm::LogFile, file://), hostile ones among them.
palace_add_test_suite(log LABELS integration
  DEPS palace::msgs palace::bus nlohmann_json::nlohmann_json opencv_imgcodecs)
add_dependencies(palace_log_tests palace_log)
palace_add_test_suite(bus LABELS unit DEPS palace::bus palace::sim_bus)
# The mission manager: mission files (unit) and the bundled mission flown in lock-step
# (rendering: one ctest entry per test, GL's threads).
palace_add_test_suite(mission LABELS integration GL_THREADS DEPS palace::sim_mission)
# palace_gcs in the loop of a simulated mission at approve_all, separate processes on udpm://
# inside a loopback-only network namespace (test/mission/gcs_in_the_loop_test.sh; needs root).
add_test(NAME mission.gcs_in_the_loop
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mission/gcs_in_the_loop_test.sh
          $<TARGET_FILE_DIR:palace_gcs> ${PROJECT_SOURCE_DIR}/data/missions/parking_lot.yaml
          ${CMAKE_CURRENT_BINARY_DIR}/gcs_in_the_loop)
set_tests_properties(mission.gcs_in_the_loop PROPERTIES LABELS "integration" TIMEOUT 600
  ENVIRONMENT "${PALACE_GL_TEST_ENVIRONMENT}")
# Record → replay → compare on the bus: a lock-step flight in separate processes recorded by
# lcm-logger, replayed by palace_mission --replay and by lcm-logplayer to palace_mission
# --follow (test/mission/replay_in_the_loop_test.sh; loopback-only namespaces, needs root).
add_test(NAME mission.replay_in_the_loop
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mission/replay_in_the_loop_test.sh
          $<TARGET_FILE_DIR:palace_mission> ${PROJECT_SOURCE_DIR}/scripts
          ${CMAKE_CURRENT_BINARY_DIR}/replay_in_the_loop)
set_tests_properties(mission.replay_in_the_loop PROPERTIES LABELS "integration" TIMEOUT 600
  ENVIRONMENT "${PALACE_GL_TEST_ENVIRONMENT}" RUN_SERIAL TRUE)
# The mission campaign's trial draws, outcomes, records, summary and merge (unit; no flight).
palace_add_test_suite(campaign LABELS unit DEPS palace_mission_campaign)
# Campaign missions that once failed, flown again whole (label regression, ~20 s each).
palace_add_test_suite(campaign_regression LABELS regression GL_THREADS
  DEPS palace_mission_campaign)
# palace_gcs_test.cpp runs palace_gcs on LCM log files (file://); palace_mission_test.cpp runs
# palace_mission --simulate.
add_dependencies(palace_mission_tests palace_gcs palace_mission)
# Whole-mission campaigns on a real one-node Slurm (label slurm): a job array of shards through
# scripts/slurm_campaign.sh, merged, equal to the unsharded run (test/campaign/, in a
# loopback-only network namespace).
find_program(PALACE_UNSHARE unshare)
find_program(PALACE_IP ip PATHS /usr/sbin /sbin)
if(PALACE_UNSHARE AND PALACE_IP)
  add_test(NAME campaign.slurm_mission_array
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/campaign/slurm_campaign_test.sh
            $<TARGET_FILE:palace_campaign> ${PROJECT_SOURCE_DIR}/scripts
            ${CMAKE_CURRENT_BINARY_DIR}/slurm_campaign)
  set_tests_properties(campaign.slurm_mission_array PROPERTIES LABELS "integration;slurm"
    TIMEOUT 900 ENVIRONMENT "${PALACE_GL_TEST_ENVIRONMENT}")
endif()
add_test(NAME msgs.every_type_has_utime_seq
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/msgs/utime_seq_check.cmake)
set_tests_properties(msgs.every_type_has_utime_seq PROPERTIES LABELS unit)
# udpm, only ever inside a private network namespace that has nothing but loopback: the
# binary itself fails (never skips) if it sees any other interface up, so it cannot send
# multicast off the machine even when run by hand (docs/messages.md, "Network").
find_program(PALACE_UNSHARE unshare)
find_program(PALACE_IP ip PATHS /usr/sbin /sbin)
add_executable(palace_msgs_udpm_tests msgs/udpm_main.cpp)
target_link_libraries(palace_msgs_udpm_tests PRIVATE palace::msgs palace::bus GTest::gtest GTest::gtest_main)
target_include_directories(palace_msgs_udpm_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
palace_set_warnings(palace_msgs_udpm_tests)
if(PALACE_UNSHARE AND PALACE_IP)
  add_test(NAME msgs.udpm_loopback_namespace
    COMMAND ${PALACE_UNSHARE} -n sh -c
      "${PALACE_IP} link set lo up && ${PALACE_IP} route add 224.0.0.0/4 dev lo && \"$0\" --gtest_filter=Udpm*"
      $<TARGET_FILE:palace_msgs_udpm_tests>)
  set_tests_properties(msgs.udpm_loopback_namespace PROPERTIES LABELS integration TIMEOUT 120
    FAIL_REGULAR_EXPRESSION "0 tests from 0 test suites ran")
  # Rendered stereo pairs over udpm, publisher and subscriber threads, 5 s per encoding at
  # 10 Hz (about 20 s): fails when a run loses more than 5 % of its frames, when no frame
  # arrives, or when a gray8 or PNG frame decodes to anything but what was sent (the bench's
  # exit status; any message of its own on stderr fails it too). Needs the bench, so not in a
  # PALACE_BUILD_BENCHMARKS=OFF build (build/asan): there the codec's unit tests stand alone.
  if(PALACE_BUILD_BENCHMARKS)
    add_test(NAME bus.image_transport_udpm_namespace
      COMMAND ${PALACE_UNSHARE} -n sh -c
        "${PALACE_IP} link set lo up && ${PALACE_IP} route add 224.0.0.0/4 dev lo && \"$0\" --duration-s 5 --rate-hz 10 --frames 10 --max-loss-fraction 0.05"
        $<TARGET_FILE:palace_bench_image_transport>)
    set_tests_properties(bus.image_transport_udpm_namespace PROPERTIES LABELS integration
      TIMEOUT 120 ENVIRONMENT "${PALACE_GL_TEST_ENVIRONMENT}"
      FAIL_REGULAR_EXPRESSION "palace_bench_image_transport: ")
  endif()
  # palace_sim and palace_fly as two processes on udpm, in the same kind of namespace.
  add_executable(palace_flight_udpm_tests flight/udpm_main.cpp)
  target_link_libraries(palace_flight_udpm_tests PRIVATE palace::bus nlohmann_json::nlohmann_json
    GTest::gtest GTest::gtest_main)
  target_compile_definitions(palace_flight_udpm_tests PRIVATE
    PALACE_TOOLS_DIR="$<TARGET_FILE_DIR:palace_sim>")
  add_dependencies(palace_flight_udpm_tests palace_sim palace_fly)
  palace_set_warnings(palace_flight_udpm_tests)
  add_test(NAME flight.udpm_loopback_namespace
    COMMAND ${PALACE_UNSHARE} -n sh -c
      "${PALACE_IP} link set lo up && ${PALACE_IP} route add 224.0.0.0/4 dev lo && \"$0\""
      $<TARGET_FILE:palace_flight_udpm_tests>)
  set_tests_properties(flight.udpm_loopback_namespace PROPERTIES LABELS integration TIMEOUT 900
    ENVIRONMENT "${PALACE_GL_TEST_ENVIRONMENT}"
    FAIL_REGULAR_EXPRESSION "0 tests from 0 test suites ran")
else()
  message(WARNING "unshare or ip not found (util-linux, iproute2): msgs.udpm_loopback_namespace not added")
endif()
