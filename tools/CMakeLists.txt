palace_add_tool(palace_cmod SOURCES palace_cmod.cpp DEPS palace::core)
foreach(tool palace_render_board palace_calibrate)
  palace_add_tool(${tool} SOURCES ${tool}.cpp
    DEPS palace::calib opencv_imgcodecs nlohmann_json::nlohmann_json)
endforeach()
include(compare.cmake)
