# palace::bus: what every process on the LCM bus shares — the simulator's lock-step protocol,
# stereo-image encoding for stereo_image_pair_t, the loopback-only network check, and LCM event
# logs (read as untrusted bytes, recorded from a bus).
file(GLOB PALACE_BUS_SOURCES CONFIGURE_DEPENDS *.cpp)
palace_add_library(bus
  SOURCES ${PALACE_BUS_SOURCES}
  PUBLIC_DEPS palace::core palace::msgs opencv_core
  PRIVATE_DEPS palace::io opencv_imgcodecs)
