find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "wrinkles: skipping the benchmarks: Google Benchmark not found (libbenchmark-dev)")
  return()
endif()
add_executable(wrinkles_bench wrinkles_bench.cpp)
target_link_libraries(wrinkles_bench PRIVATE wrinkles::core wrinkles_reference wrinkles_procedural benchmark::benchmark
  wrinkles_warnings)
target_include_directories(wrinkles_bench PRIVATE ${PROJECT_SOURCE_DIR}/src/core)  # frame_layout.h: the streamed bytes
# The plain kernel and the floors are compiled as the core is (no errno from sqrt, no trapping math),
# so a ratio compares kernels, not compiler flags.
target_compile_options(wrinkles_bench PRIVATE $<${WRINKLES_GNU_LIKE}:-ffp-contract=off -fno-math-errno -fno-trapping-math>)
if(WRINKLES_HAVE_IO)  # the weights_blender case loads assets/blender/sleeve.glb
  target_link_libraries(wrinkles_bench PRIVATE wrinkles::io)
  target_compile_definitions(wrinkles_bench PRIVATE WRINKLES_BENCH_HAVE_IO=1 WRINKLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(TARGET wrinkles_app)
  add_executable(wrinkles_gl_bench gl_bench.cpp)
  target_link_libraries(wrinkles_gl_bench PRIVATE wrinkles::gl wrinkles_app wrinkles_procedural PkgConfig::EPOXY benchmark::benchmark
    wrinkles_warnings)
  if(WRINKLES_HAVE_VULKAN)  # the vk_vs_gl_compute case
    target_link_libraries(wrinkles_gl_bench PRIVATE wrinkles::vk)
    target_compile_definitions(wrinkles_gl_bench PRIVATE WRINKLES_BENCH_HAVE_VULKAN=1)
  endif()
endif()
