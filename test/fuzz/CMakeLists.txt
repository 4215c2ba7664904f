# libFuzzer targets (docs/fuzzing.md): <name>_fuzz.cpp, each an LLVMFuzzerTestOneInput on one
# parser or decoder of external bytes.
#  - PALACE_FUZZ (Clang): palace_fuzz_<name> with libFuzzer's main (-fsanitize=fuzzer; the
#    libraries are instrumented by cmake/PalaceSanitizers.cmake); scripts/fuzz.sh runs them.
#  - the normal build (PALACE_BUILD_TESTS): palace_fuzz_<name>_replay, the same source with
#    fuzz_replay_main.cpp.
# Either way ctest's fuzz.<name> (label unit) runs it once on every committed seed
# (seeds/<name>/), every input that once crashed it (regressions/<name>/), the generated seeds
# (palace_fuzz_seeds, the fixture fuzz.seeds) and the repository's own files of its format.
set(PALACE_FUZZ_GENERATED_SEEDS ${CMAKE_CURRENT_BINARY_DIR}/generated_seeds)

add_executable(palace_fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(palace_fuzz_seeds PRIVATE palace::bus palace::mission palace::sim)
palace_set_warnings(palace_fuzz_seeds)
add_test(NAME fuzz.seeds COMMAND palace_fuzz_seeds ${PALACE_FUZZ_GENERATED_SEEDS})
set_tests_properties(fuzz.seeds PROPERTIES LABELS unit FIXTURES_SETUP palace_fuzz_seeds)
# Everything scripts/fuzz.sh needs: cmake --build <dir> --target palace_fuzz.
add_custom_target(palace_fuzz DEPENDS palace_fuzz_seeds)

#   palace_add_fuzz_target(<name> DEPS <libraries> [SOURCES <more sources>]
#                          [INCLUDES <folders>] [INPUTS <more input folders>])
function(palace_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "DEPS;SOURCES;INCLUDES;INPUTS" ${ARGN})
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}
    ${PALACE_FUZZ_GENERATED_SEEDS}/${name} ${ARG_INPUTS})
  if(PALACE_FUZZ)
    set(exe palace_fuzz_${name})
    add_executable(${exe} ${name}_fuzz.cpp ${ARG_SOURCES})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    # libFuzzer refuses a missing corpus folder; -runs=0 runs each input once.
    set(args -runs=0)
    foreach(dir ${inputs})
      if(EXISTS ${dir} OR dir MATCHES "^${PALACE_FUZZ_GENERATED_SEEDS}")
        list(APPEND args ${dir})
      endif()
    endforeach()
  else()
    set(exe palace_fuzz_${name}_replay)
    add_executable(${exe} ${name}_fuzz.cpp fuzz_replay_main.cpp ${ARG_SOURCES})
    set(args ${inputs})
  endif()
  target_link_libraries(${exe} PRIVATE ${ARG_DEPS})
  target_include_directories(${exe} PRIVATE ${ARG_INCLUDES})
  palace_set_warnings(${exe})
  add_dependencies(palace_fuzz ${exe})
  add_test(NAME fuzz.${name} COMMAND ${exe} ${args})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS unit FIXTURES_REQUIRED palace_fuzz_seeds)
endfunction()

palace_add_fuzz_target(camera_model DEPS palace::core)
palace_add_fuzz_target(pfm DEPS palace::core)
palace_add_fuzz_target(world DEPS palace::sim INPUTS ${PROJECT_SOURCE_DIR}/data/worlds)
palace_add_fuzz_target(trajectory DEPS palace::sim)
palace_add_fuzz_target(mission_plan DEPS palace::mission INPUTS ${PROJECT_SOURCE_DIR}/data/missions)
palace_add_fuzz_target(flight_plan DEPS palace::sim_bus)
palace_add_fuzz_target(rangefinder DEPS palace::drivers)
palace_add_fuzz_target(camera_frame DEPS palace::drivers)
palace_add_fuzz_target(v4l2_logic DEPS palace::drivers)
palace_add_fuzz_target(stereo_image DEPS palace::bus opencv_core)
palace_add_fuzz_target(lcm_messages DEPS palace::bus palace::mission palace::msgs opencv_core)
palace_add_fuzz_target(mission_node DEPS palace::mission palace::sim)
palace_add_fuzz_target(sim_bus DEPS palace::sim_bus)
# palace_log's reader (palace::bus) and decoders (the tool's own, tools/log/, compiled in).
palace_add_fuzz_target(lcm_log DEPS palace::msgs palace::bus opencv_core
  SOURCES ${PROJECT_SOURCE_DIR}/tools/log/message_types.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/tools)
