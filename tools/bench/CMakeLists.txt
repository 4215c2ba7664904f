find_package(benchmark REQUIRED)

# Benchmarks are built, never run by ctest: speed is measured by hand (machines are noisy).
add_executable(palace_bench_camera cahvor_projection_bench.cpp)
target_link_libraries(palace_bench_camera PRIVATE palace::core opencv_calib3d benchmark::benchmark)
palace_set_warnings(palace_bench_camera)

add_executable(palace_bench_render render_bench.cpp)
target_link_libraries(palace_bench_render PRIVATE palace::sim benchmark::benchmark)
target_compile_definitions(palace_bench_render PRIVATE PALACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
palace_set_warnings(palace_bench_render)
