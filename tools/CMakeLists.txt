palace_add_tool(palace_cmod SOURCES palace_cmod.cpp DEPS palace::core)
foreach(tool palace_render_board palace_calibrate)
  palace_add_tool(${tool} SOURCES ${tool}.cpp
    DEPS palace::calib opencv_imgcodecs nlohmann_json::nlohmann_json)
endforeach()
include(compare.cmake)
palace_add_tool(palace_world SOURCES palace_world.cpp DEPS palace::sim nlohmann_json::nlohmann_json)
foreach(tool palace_render palace_trajectory)
  palace_add_tool(${tool} SOURCES ${tool}.cpp
    DEPS palace::sim opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
  target_compile_definitions(${tool} PRIVATE PALACE_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endforeach()
palace_add_tool(palace_stereo SOURCES palace_stereo.cpp
  DEPS palace::stereo opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
palace_add_tool(palace_slad SOURCES palace_slad.cpp
  DEPS palace::slad palace::stereo opencv_imgcodecs nlohmann_json::nlohmann_json)
# palace_campaign: Monte Carlo campaigns on rendered scenes (docs/campaign.md).
palace_add_tool(palace_campaign
  SOURCES campaign/palace_campaign.cpp campaign/slad_campaign.cpp campaign/experiments.cpp
          campaign/trial_record.cpp campaign/campaign_summary.cpp campaign/campaign_plot.cpp
          campaign/trial_pictures.cpp
  DEPS palace::sim palace::stereo palace::slad opencv_imgcodecs opencv_imgproc
       nlohmann_json::nlohmann_json)
target_include_directories(palace_campaign PRIVATE ${PROJECT_SOURCE_DIR}/tools)
