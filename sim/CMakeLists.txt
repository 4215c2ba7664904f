# The simulator: uses palace::core only, loads GL at run time (no GL library is linked).
file(GLOB PALACE_SIM_SOURCES CONFIGURE_DEPENDS *.cpp)
palace_add_library(sim
  SOURCES ${PALACE_SIM_SOURCES}
  PUBLIC_DEPS palace::core opencv_core
  PRIVATE_DEPS ${CMAKE_DL_LIBS} yaml-cpp opencv_imgproc palace::io)
# Its GL function-pointer types live in an anonymous namespace that GlContext::Impl uses:
# compiled inside a unity source that is a warning (-Wsubobject-linkage), so it stays alone.
set_source_files_properties(gl_context.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# palace/sim/gl_context.hpp includes <GL/glcorearb.h> (Khronos' core-profile header; Debian's
# libgl-dev), so palace::sim's users compile against it: found here so that its absence is a
# clear configure error, and again by palaceConfig.cmake for an installed palace. The compiler's
# default search finds it (and the EGL headers gl_context.cpp includes), so it adds no include
# folder: an -isystem of the (cross) root's /usr/include would break libstdc++'s #include_next.
find_path(PALACE_GL_INCLUDE_DIR GL/glcorearb.h REQUIRED
  DOC "The folder holding GL/glcorearb.h, which palace/sim/gl_context.hpp includes")

# palace_sim on the LCM bus (sim/bus/): the Simulation's samples as palace's messages, the
# vehicle's requests, real-time and lock-step pacing.
file(GLOB PALACE_SIM_BUS_SOURCES CONFIGURE_DEPENDS bus/*.cpp)
palace_add_library(sim_bus
  SOURCES ${PALACE_SIM_BUS_SOURCES}
  PUBLIC_DEPS palace::sim palace::bus palace::msgs)

# A whole simulated mission in one process (sim/mission/): the simulator and palace_mission's
# node on one memq:// bus in lock-step, with the truth alongside.
file(GLOB PALACE_SIM_MISSION_SOURCES CONFIGURE_DEPENDS mission/*.cpp)
palace_add_library(sim_mission
  SOURCES ${PALACE_SIM_MISSION_SOURCES}
  PUBLIC_DEPS palace::sim_bus palace::mission palace::sim)
