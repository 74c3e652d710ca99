# Each test program is built when what it tests was built: the core's with GoogleTest alone, the io's
# with wrinkles::io, the rest (GL, the tool, the viewer) with the tool. Without GoogleTest only the
# dependency-free core check (core/smoke_test.cpp) runs.
add_executable(wrinkles_core_smoke core/smoke_test.cpp)
target_link_libraries(wrinkles_core_smoke PRIVATE wrinkles::core wrinkles_warnings)
target_compile_options(wrinkles_core_smoke PRIVATE -UNDEBUG)
add_test(NAME core.smoke COMMAND wrinkles_core_smoke)

find_package(GTest QUIET)
if(NOT GTest_FOUND)
  message(STATUS "wrinkles: skipping the GoogleTest suites: GoogleTest not found (libgtest-dev)")
  return()
endif()
include(GoogleTest)

add_executable(wrinkles_core_tests
  core/welding_test.cpp
  core/topology_test.cpp
  core/topology_io_test.cpp
  core/weights_test.cpp
  core/strain_test.cpp
  core/kernels_test.cpp
  core/compact_test.cpp
  core/tasks_test.cpp
  core/contract_test.cpp
  core/gpu_data_test.cpp
  core/reference_test.cpp
  core/thread_pool_test.cpp
  core/procedural_test.cpp
  core/blend_test.cpp
  core/names_test.cpp
  core/status_test.cpp
  core/masks_test.cpp
  core/curves_test.cpp
  core/composite_test.cpp
)
# kernels_test reaches the core's internal kernel switch (src/core/kernels.h).
target_include_directories(wrinkles_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/core)
target_link_libraries(wrinkles_core_tests PRIVATE wrinkles::core wrinkles_reference wrinkles_procedural GTest::gtest_main
  wrinkles_warnings)
# Asserts stay on in tests, whatever the build type.
target_compile_options(wrinkles_core_tests PRIVATE -UNDEBUG)
# The tests call the core's inline area formula (src/core/area.h) and compare bits with the library's:
# compiled as the core is, without FMA contraction (aarch64's GCC contracts by default).
target_compile_options(wrinkles_core_tests PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-ffp-contract=off>)
target_compile_definitions(wrinkles_core_tests PRIVATE WRINKLES_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/core/data")
if(WRINKLES_TSAN)
  # ThreadSanitizer builds run the program directly (scripts/test.sh), not through a discovery step.
  add_test(NAME core.all_under_tsan COMMAND wrinkles_core_tests)
else()
  gtest_discover_tests(wrinkles_core_tests DISCOVERY_TIMEOUT 60)
endif()

if(NOT WRINKLES_HAVE_IO)
  return()
endif()
add_executable(wrinkles_io_tests
  io/png_test.cpp
  io/strain_reference_test.cpp
  io/atomic_file_test.cpp
  io/image_test.cpp
  io/gltf_test.cpp
  io/gltf_extensions_test.cpp
  io/gltf_draco_test.cpp
  io/gltf_pose_test.cpp
  io/gltf_write_test.cpp
  io/instance_test.cpp
  io/transform_test.cpp
  io/precision_test.cpp
  io/compact_test.cpp
  io/rig_test.cpp
  io/capture_test.cpp
)
target_link_libraries(wrinkles_io_tests PRIVATE wrinkles::core wrinkles::io wrinkles_reference PNG::PNG PkgConfig::STB nlohmann_json::nlohmann_json
  GTest::gtest_main wrinkles_warnings)
target_compile_definitions(wrinkles_io_tests PRIVATE WRINKLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(wrinkles_io_tests PRIVATE -UNDEBUG)
gtest_discover_tests(wrinkles_io_tests DISCOVERY_TIMEOUT 60)

# The Vulkan backend on lavapipe with the validation layer on (mesa-vulkan-drivers, vulkan-validationlayers).
if(WRINKLES_HAVE_VULKAN)
  add_executable(wrinkles_vk_tests vk/vk_weights_test.cpp)
  target_link_libraries(wrinkles_vk_tests PRIVATE wrinkles::core wrinkles::io wrinkles::vk GTest::gtest_main wrinkles_warnings)
  target_compile_definitions(wrinkles_vk_tests PRIVATE WRINKLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(wrinkles_vk_tests PRIVATE -UNDEBUG)
  # Under AddressSanitizer, leak checking is off for processes that load the Vulkan driver: lavapipe
  # leaves 256 bytes from a module it has unloaded (so LeakSanitizer cannot even name it); every other
  # check stays on.
  gtest_discover_tests(wrinkles_vk_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

if(NOT WRINKLES_HAVE_TOOLS)
  message(STATUS "wrinkles: skipping the GL and tool tests: the tool is not built")
  return()
endif()
add_executable(wrinkles_tests
  tools/composite_test.cpp
  tools/cli_reference_test.cpp
  tools/weights_test.cpp
  gl/weights_gpu_test.cpp
  gl/texture_path_test.cpp
  gl/texture_test.cpp
  gl/gl_host_state_test.cpp
  gl/gl_errors_test.cpp
  gl/gpu_contract_test.cpp
  gl/mesh_test.cpp
  gl/camera_test.cpp
  gl/blur_taps_test.cpp
  gl/shader_include_test.cpp
  gl/context_test.cpp
  gl/render_target_test.cpp
  gl/character_gpu_test.cpp
  gl/glsl_test.cpp
  gl/program_test.cpp
  gl/renderer_test.cpp
  gl/window_test.cpp
  gl/gl_contract_test.cpp
  tools/demo_test.cpp
  tools/demo_scenes_test.cpp
  tools/character_test.cpp
  tools/readme_test.cpp
  tools/cli_test.cpp
  tools/example_test.cpp
  tools/inspect_test.cpp
  tools/main_test.cpp
  tools/render_test.cpp
  tools/rig_test.cpp
  tools/label_test.cpp
  tools/strain_plot_test.cpp
  ../tools/label.cpp
  ../tools/strain_plot.cpp
)
target_link_libraries(wrinkles_tests PRIVATE wrinkles::core wrinkles::io wrinkles::gl wrinkles_app wrinkles_reference wrinkles_procedural wrinkles_demo_scenes
  PkgConfig::EPOXY PNG::PNG PkgConfig::STB nlohmann_json::nlohmann_json GTest::gtest_main wrinkles_warnings)
# blur_taps_test reaches the GL layer's internal blur kernel (src/gl/blur_taps.h).
target_include_directories(wrinkles_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/gl)
target_compile_definitions(wrinkles_tests PRIVATE WRINKLES_CLI="$<TARGET_FILE:wrinkles_cli>" WRINKLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(wrinkles_tests wrinkles_cli)
if(WRINKLES_HAVE_VIEWER)
  target_sources(wrinkles_tests PRIVATE viewer/viewer_test.cpp)
  target_compile_definitions(wrinkles_tests PRIVATE WRINKLES_HAVE_VIEWER=1)
endif()
target_compile_options(wrinkles_tests PRIVATE -UNDEBUG)
if(WRINKLES_HAVE_VULKAN)
  target_compile_definitions(wrinkles_tests PRIVATE WRINKLES_HAVE_VULKAN=1)
endif()
gtest_discover_tests(wrinkles_tests DISCOVERY_TIMEOUT 60)


# The GLSL library compiles for OpenGL; every pipeline shader and the library compile for Vulkan,
# pass spirv-val and translate to HLSL (spirv-cross); Debian's glslang-tools, spirv-tools, spirv-cross.
find_program(WRINKLES_GLSLANG glslangValidator REQUIRED)
add_test(NAME glsl.wrinkles_library
  COMMAND ${WRINKLES_GLSLANG} -G -I${PROJECT_SOURCE_DIR}/shaders -I${PROJECT_SOURCE_DIR}/include/wrinkles
          ${PROJECT_SOURCE_DIR}/shaders/wrinkles_library.frag -o ${CMAKE_CURRENT_BINARY_DIR}/wrinkles_library_gl.spv)
list(LENGTH WRINKLES_VULKAN_SHADERS wrinkles_vulkan_count)
add_test(NAME shaders.vulkan_and_hlsl
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_shaders.sh ${PROJECT_BINARY_DIR}/shaders ${CMAKE_CURRENT_BINARY_DIR}/shader_check
          ${wrinkles_vulkan_count})
# The compute pipeline's HLSL compiled back by glslang and run on Vulkan (lavapipe) against the built-in SPIR-V and the CPU.
if(WRINKLES_HAVE_VULKAN AND WRINKLES_COMPUTE_TRANSLATED)
  list(LENGTH WRINKLES_COMPUTE_SPIRV wrinkles_compute_count)
  add_test(NAME shaders.hlsl_runs_on_vulkan
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_hlsl.sh ${PROJECT_BINARY_DIR}/shaders ${CMAKE_CURRENT_BINARY_DIR}/hlsl_check
            $<TARGET_FILE:wrinkles_cli> ${wrinkles_compute_count})
  set_tests_properties(shaders.hlsl_runs_on_vulkan PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# The GLFW window test needs a display: run it under Xvfb (Debian's xvfb and xauth; install-deps.sh).
find_program(WRINKLES_XVFB_RUN xvfb-run)
if(WRINKLES_XVFB_RUN)
  add_test(NAME gl.window_under_xvfb
    COMMAND ${WRINKLES_XVFB_RUN} -a -s "-screen 0 640x480x24"
            $<TARGET_FILE:wrinkles_tests> --gtest_filter=Window.*)
  set_tests_properties(gl.window_under_xvfb PROPERTIES ENVIRONMENT "WRINKLES_REQUIRE_DISPLAY=1")
endif()
