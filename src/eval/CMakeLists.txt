# The judging of landing answers against the simulator's truth (truth grids, visibility, the
# roomiest visible safe site, trial verdicts): campaign code, never flight code.
file(GLOB PALACE_EVAL_SOURCES CONFIGURE_DEPENDS *.cpp)
palace_add_library(eval
  SOURCES ${PALACE_EVAL_SOURCES}
  PUBLIC_DEPS palace::sim palace::core opencv_core)
