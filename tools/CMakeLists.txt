# The sources' version for the records tools write (build_info.hpp), remade at every build
# and rewritten only when it changes.
set(PALACE_BUILD_INFO ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp)
add_custom_target(palace_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${PALACE_BUILD_INFO}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/PalaceBuildInfo.cmake
  BYPRODUCTS ${PALACE_BUILD_INFO}
  COMMENT "palace build version"
  VERBATIM)
add_library(palace_tools_build_info STATIC ${PALACE_BUILD_INFO} version_option.cpp cli.cpp)
target_link_libraries(palace_tools_build_info PUBLIC palace::core nlohmann_json::nlohmann_json)
target_include_directories(palace_tools_build_info PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(palace_tools_build_info palace_build_info)
palace_set_warnings(palace_tools_build_info)
# Counts heap allocations (heap_count.hpp) in the programs that link it: the SLAD and stereo
# tests and benches.
# An object library, so the replacement operator new is always linked in.
add_library(palace_heap_count OBJECT heap_count.cpp)
target_include_directories(palace_heap_count INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
palace_set_warnings(palace_heap_count)

# glog set up quietly for the tools that run Ceres (solver_logging.hpp).
add_library(palace_tools_solver_logging STATIC solver_logging.cpp)
target_link_libraries(palace_tools_solver_logging PUBLIC palace::io PRIVATE glog::glog)
target_include_directories(palace_tools_solver_logging PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
palace_set_warnings(palace_tools_solver_logging)

palace_add_tool(palace_cmod SOURCES palace_cmod.cpp DEPS palace::core)
foreach(tool palace_render_board palace_calibrate)
  palace_add_tool(${tool} SOURCES ${tool}.cpp
    DEPS palace::calib palace::io palace_tools_solver_logging opencv_imgcodecs
         nlohmann_json::nlohmann_json)
endforeach()
include(compare.cmake)
palace_add_tool(palace_world SOURCES palace_world.cpp DEPS palace::sim nlohmann_json::nlohmann_json)
foreach(tool palace_render palace_trajectory)
  palace_add_tool(${tool} SOURCES ${tool}.cpp
    DEPS palace::sim palace::io opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
endforeach()
# palace_render's truth grid is the campaign's (palace::eval).
target_link_libraries(palace_render PRIVATE palace::eval)
palace_add_tool(palace_stereo SOURCES palace_stereo.cpp
  DEPS palace::stereo palace::io opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
palace_add_tool(palace_slad SOURCES palace_slad.cpp
  DEPS palace::slad palace::stereo palace::io opencv_imgcodecs nlohmann_json::nlohmann_json)
# The whole-mission campaign's logic (trial draws, outcomes, summary, merge), a library for
# palace_campaign and its unit tests (test/campaign/).
add_library(palace_mission_campaign STATIC campaign/mission_campaign.cpp campaign/experiments.cpp
  mission/mission_report.cpp)
target_link_libraries(palace_mission_campaign PUBLIC palace::sim_mission palace::io
  palace_tools_build_info opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
target_include_directories(palace_mission_campaign PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
palace_set_warnings(palace_mission_campaign)
# palace_campaign: Monte Carlo campaigns on rendered scenes (docs/campaign.md).
palace_add_tool(palace_campaign
  SOURCES campaign/palace_campaign.cpp campaign/slad_campaign.cpp
          campaign/trial_record.cpp campaign/campaign_summary.cpp campaign/campaign_plot.cpp
          campaign/trial_pictures.cpp
  DEPS palace_mission_campaign palace::eval palace::sim palace::stereo palace::slad palace::io opencv_imgcodecs
       opencv_imgproc nlohmann_json::nlohmann_json)
target_include_directories(palace_campaign PRIVATE ${PROJECT_SOURCE_DIR}/tools)
# palace_track: tracker and MPE on image sequences and rendered sequences (docs/tracking.md).
# palace::sim only for the rig geometry of a rendered sequence (T_body_from_rig).
palace_add_tool(palace_track
  SOURCES palace_track.cpp track/frames_csv.cpp track/sequence_run.cpp track/contact_sheet.cpp
  DEPS palace::track palace::mpe palace::sim palace::io opencv_imgcodecs opencv_imgproc
       nlohmann_json::nlohmann_json)
target_include_directories(palace_track PRIVATE ${PROJECT_SOURCE_DIR}/tools)
# The flying simulator on the bus, and its scripted client (docs/flight_sim.md).
foreach(tool palace_sim palace_fly)
  palace_add_tool(${tool} SOURCES ${tool}.cpp
    DEPS palace::sim_bus palace::io nlohmann_json::nlohmann_json)
endforeach()
# The operator's ground station: mission files, signed commands, status (docs/mission.md).
# The laser rangefinder on its serial line, publishing on LCM (docs/drivers.md).
palace_add_tool(palace_rangefinder SOURCES palace_rangefinder.cpp
  DEPS palace::drivers palace::msgs nlohmann_json::nlohmann_json)
# The stereo cameras (Aravis or V4L2), publishing stereo pairs and the ground's JPEG stream on
# LCM (docs/drivers.md).
palace_add_tool(palace_camera SOURCES palace_camera.cpp
  DEPS palace::camera_io palace::bus palace::msgs opencv_imgproc nlohmann_json::nlohmann_json)
palace_add_tool(palace_gcs SOURCES palace_gcs.cpp
  DEPS palace::mission palace::msgs nlohmann_json::nlohmann_json)
# The flight-log tool: LCM logs listed, exported as CSV and PNG, cut and compared (docs/logs.md).
palace_add_tool(palace_log
  SOURCES palace_log.cpp log/message_types.cpp log/log_cli.cpp
          log/log_export.cpp log/log_compare.cpp
  DEPS palace::msgs palace::bus palace::io opencv_imgcodecs nlohmann_json::nlohmann_json)
# The mission manager: the daemon on LCM, or a whole simulated mission with its report
# (docs/mission.md). palace::sim for the built-in rig's geometry and --simulate.
palace_add_tool(palace_mission
  SOURCES palace_mission.cpp mission/mission_report.cpp
  DEPS palace::sim_mission palace::io nlohmann_json::nlohmann_json opencv_imgcodecs
       opencv_imgproc)
target_include_directories(palace_mission PRIVATE ${PROJECT_SOURCE_DIR}/tools)
