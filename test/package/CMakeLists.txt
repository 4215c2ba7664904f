# A downstream project: find_package(palace) must give palace::palace, which alone must bring
# every component and everything they need (main.cpp calls into each).
cmake_minimum_required(VERSION 3.25)
project(palace_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(palace 0.1 REQUIRED)

# Every library an exported target links must be something a consumer has: a target (from
# palaceConfig.cmake's find_dependency calls), a file, a flag, or a library the linker finds.
# A name that is none of these would only fail at link time, or link the wrong thing.
foreach(component core calib stereo slad sim eval msgs bus sim_bus palace)
  get_target_property(libs palace::${component} INTERFACE_LINK_LIBRARIES)
  foreach(lib IN LISTS libs)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" lib "${lib}")
    # (Generator expressions other than LINK_ONLY cannot be judged here.)
    if(TARGET "${lib}" OR lib MATCHES "^-|\\$<" OR (IS_ABSOLUTE "${lib}" AND EXISTS "${lib}"))
      continue()
    endif()
    if(lib MATCHES "::")
      message(FATAL_ERROR "palace::${component} links ${lib}, which is not defined here")
    endif()
    find_library(_palace_lib_${lib} ${lib})
    if(NOT _palace_lib_${lib})
      message(FATAL_ERROR "palace::${component} links ${lib}, which is neither a target nor a library found here")
    endif()
  endforeach()
endforeach()

add_executable(palace_consumer main.cpp)
target_link_libraries(palace_consumer PRIVATE palace::palace)
# The installed data, as palaceConfig.cmake reports it.
target_compile_definitions(palace_consumer PRIVATE PALACE_CONSUMER_DATA_DIR="${palace_DATA_DIR}")
