find_package(benchmark REQUIRED)

# Benchmarks are built, never run by ctest: speed is measured by hand (machines are noisy).
# Every bench answers --version as the tools do (tools/build_info.hpp); the Google Benchmark
# programs get main() from bench_main.cpp.
add_library(palace_bench_main OBJECT bench_main.cpp)
target_link_libraries(palace_bench_main PUBLIC benchmark::benchmark palace_tools_build_info)
palace_set_warnings(palace_bench_main)

add_executable(palace_bench_camera cahvor_projection_bench.cpp)
target_link_libraries(palace_bench_camera PRIVATE palace::core opencv_calib3d palace_bench_main)
palace_set_warnings(palace_bench_camera)

add_executable(palace_bench_render render_bench.cpp)
target_link_libraries(palace_bench_render PRIVATE palace::sim palace_bench_main)
target_compile_definitions(palace_bench_render PRIVATE PALACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
palace_set_warnings(palace_bench_render)

add_executable(palace_bench_stereo stereo_bench.cpp)
target_link_libraries(palace_bench_stereo PRIVATE palace::stereo opencv_calib3d opencv_imgcodecs
  nlohmann_json::nlohmann_json palace_heap_count palace_tools_build_info)
target_compile_definitions(palace_bench_stereo PRIVATE
  PALACE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
palace_set_warnings(palace_bench_stereo)

add_executable(palace_bench_slad slad_bench.cpp)
target_link_libraries(palace_bench_slad PRIVATE palace::slad palace::sim palace::stereo
  palace_heap_count palace_bench_main)
target_compile_definitions(palace_bench_slad PRIVATE PALACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
palace_set_warnings(palace_bench_slad)

# Its own main (bench_main.cpp's plus --real-images, the accuracy table of docs/tracking.md).
add_executable(palace_bench_track track_bench.cpp)
target_link_libraries(palace_bench_track PRIVATE palace::track opencv_imgproc opencv_imgcodecs
  benchmark::benchmark nlohmann_json::nlohmann_json palace_heap_count palace_tools_build_info)
target_compile_definitions(palace_bench_track PRIVATE
  PALACE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
palace_set_warnings(palace_bench_track)

# Stereo pairs over LCM udpm (gray8, PNG, JPEG): loss, latency, size, codec times. Its own main;
# udpm only in a loopback-only namespace (scripts/bench-image-transport.sh).
add_executable(palace_bench_image_transport image_transport_bench.cpp)
target_link_libraries(palace_bench_image_transport PRIVATE palace::bus palace::sim palace::msgs
  nlohmann_json::nlohmann_json palace_tools_build_info Threads::Threads)
palace_set_warnings(palace_bench_image_transport)

# The flying simulator's speed: a 3-minute lock-step mission with stereo (docs/flight_sim.md).
add_executable(palace_bench_sim sim_bench.cpp)
target_link_libraries(palace_bench_sim PRIVATE palace::sim_bus nlohmann_json::nlohmann_json
  palace_tools_build_info)
target_compile_definitions(palace_bench_sim PRIVATE PALACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
palace_set_warnings(palace_bench_sim)
