# The simulator: uses palace::core only, loads GL at run time (no GL library is linked).
file(GLOB PALACE_SIM_SOURCES CONFIGURE_DEPENDS *.cpp)
palace_add_library(sim
  SOURCES ${PALACE_SIM_SOURCES}
  PUBLIC_DEPS palace::core opencv_core
  PRIVATE_DEPS ${CMAKE_DL_LIBS} yaml-cpp opencv_imgproc)
