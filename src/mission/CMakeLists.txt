# The mission manager (thesis ch. 3): mission files, the landing procedure, the site finder's
# worker thread, and the LCM node palace_mission runs. Flight code: it never links the simulator.
file(GLOB PALACE_MISSION_SOURCES CONFIGURE_DEPENDS *.cpp)
palace_add_library(mission
  SOURCES ${PALACE_MISSION_SOURCES}
  PUBLIC_DEPS palace::core palace::stereo palace::slad palace::track palace::mpe palace::bus
    palace::msgs opencv_core Threads::Threads
  PRIVATE_DEPS yaml-cpp OpenSSL::Crypto)
