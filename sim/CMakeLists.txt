# The simulator: uses palace::core only, loads GL at run time (no GL library is linked).
file(GLOB PALACE_SIM_SOURCES CONFIGURE_DEPENDS *.cpp)
palace_add_library(sim
  SOURCES ${PALACE_SIM_SOURCES}
  PUBLIC_DEPS palace::core opencv_core
  PRIVATE_DEPS ${CMAKE_DL_LIBS} yaml-cpp opencv_imgproc)
# Its GL function-pointer types live in an anonymous namespace that GlContext::Impl uses:
# compiled inside a unity source that is a warning (-Wsubobject-linkage), so it stays alone.
set_source_files_properties(gl_context.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
