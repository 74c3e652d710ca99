cmake_minimum_required(VERSION 3.25)
project(wrinkles VERSION 0.1.0 LANGUAGES CXX)

# Options are prefixed with the project name (STYLE.md 11).
option(WRINKLES_WERROR "Treat compiler warnings as errors" OFF)
option(WRINKLES_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
# Tests and benchmarks are built by default only when this is the top-level project (not inside an
# engine's build through add_subdirectory).
option(WRINKLES_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(WRINKLES_BUILD_BENCH "Build wrinkles_bench (Google Benchmark)" ${PROJECT_IS_TOP_LEVEL})
option(WRINKLES_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)  # a parent project's choice is its own
endif()

find_package(Threads REQUIRED)
find_package(meshoptimizer REQUIRED)

# Warnings for every target of this project, applied through an interface target.
add_library(wrinkles_warnings INTERFACE)
target_compile_options(wrinkles_warnings INTERFACE -Wall -Wextra -Wshadow -Wpedantic -Wconversion -Wno-sign-conversion)
if(WRINKLES_WERROR)
  target_compile_options(wrinkles_warnings INTERFACE -Werror)
endif()
if(WRINKLES_FUZZ)
  # Everything instrumented for coverage and checked by ASan + UBSan; only fuzz targets link libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(WRINKLES_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- core: math on caller-owned buffers; no GPU, no files, no exceptions ------------------------
add_library(wrinkles_core
  src/core/welding.cpp
  src/core/topology.cpp
  src/core/weights.cpp
  src/core/reference.cpp
  src/core/thread_pool.cpp
  src/core/procedural.cpp
  src/core/procedural_maps.cpp
  src/core/kernels.cpp
  src/core/names.cpp
  src/core/curves.cpp
  src/core/composite.cpp
)
add_library(wrinkles::core ALIAS wrinkles_core)
target_include_directories(wrinkles_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/shaders)
# No FMA contraction: the portable and AVX2 kernels must round alike (src/core/kernels.h).
target_compile_options(wrinkles_core PRIVATE -ffp-contract=off -fno-math-errno -fno-trapping-math)
target_link_libraries(wrinkles_core
  PUBLIC Threads::Threads
  PRIVATE meshoptimizer::meshoptimizer wrinkles_warnings)

# --- io: files (PNG); untrusted data is validated here ----------------------------------------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(PNG REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(draco REQUIRED)
find_package(nlohmann_json REQUIRED)
add_library(wrinkles_io
  src/io/png.cpp
  src/io/image.cpp
  src/io/atomic_file.cpp
  src/io/gltf.cpp
  src/io/gltf_extensions.cpp
  src/io/gltf_draco.cpp
  src/io/gltf_pose.cpp
  src/io/instance.cpp
  src/io/rig.cpp
  src/io/character.cpp
  src/io/gltf_write.cpp
)
add_library(wrinkles::io ALIAS wrinkles_io)
target_link_libraries(wrinkles_io PUBLIC wrinkles::core PRIVATE PNG::PNG TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
  meshoptimizer::meshoptimizer draco::draco PkgConfig::STB wrinkles_warnings)

# --- gl: the OpenGL 4.5 backend (EGL headless, or a window's context); shaders embedded ------------
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
set(WRINKLES_SHADER_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/wrinkles_shared.h
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/wrinkles_gpu.h
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/wrinkles.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/common.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/deform.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/frame.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/vertex_weight.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/deform.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/face_weights.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/gather_weights.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/weights_readback.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/accumulate.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/accumulate.geom
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/accumulate.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/uv_raster.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/uv_raster.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/fullscreen.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/blur.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/shade.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/shade.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/blend_check.comp
)
set(WRINKLES_EMBEDDED_SHADERS ${CMAKE_CURRENT_BINARY_DIR}/generated/shaders_embedded.cpp)
add_custom_command(OUTPUT ${WRINKLES_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} "-DOUT=${WRINKLES_EMBEDDED_SHADERS}" "-DFILES=${WRINKLES_SHADER_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${WRINKLES_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding shaders" VERBATIM)
add_library(wrinkles_gl
  src/gl/context.cpp
  src/gl/program.cpp
  src/gl/mesh.cpp
  src/gl/renderer.cpp
  src/gl/character_gpu.cpp
  src/gl/window.cpp
  ${WRINKLES_EMBEDDED_SHADERS}
)
add_library(wrinkles::gl ALIAS wrinkles_gl)
target_include_directories(wrinkles_gl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/gl)
target_link_libraries(wrinkles_gl PUBLIC wrinkles::core wrinkles::io PkgConfig::EPOXY PRIVATE PkgConfig::GLFW wrinkles_warnings)

# --- viewer: Dear ImGui (Debian's libimgui-dev: the library, and its GLFW / OpenGL 3 backends, which
# Debian ships as sources in the package's examples folder and which are compiled from there) -------
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
set(WRINKLES_IMGUI_BACKENDS /usr/share/doc/libimgui-dev/examples/backends CACHE PATH "Dear ImGui backend sources")
# Minimal Debian images may drop /usr/share/doc (dpkg path-exclude): then the tool is built without
# `wrinkles view`, which says so when run.
if(EXISTS ${WRINKLES_IMGUI_BACKENDS}/imgui_impl_glfw.cpp AND EXISTS ${WRINKLES_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
  set(WRINKLES_HAVE_VIEWER ON)
  add_library(wrinkles_imgui_backends STATIC
    ${WRINKLES_IMGUI_BACKENDS}/imgui_impl_glfw.cpp
    ${WRINKLES_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
  target_include_directories(wrinkles_imgui_backends PUBLIC /usr/include/imgui/backends)
  target_link_libraries(wrinkles_imgui_backends PUBLIC PkgConfig::IMGUI PkgConfig::GLFW ${CMAKE_DL_LIBS})
  # Third-party code: ImGui 1.86's GL loader indexes past a function-pointer array by design (UBSan
  # flags it), so UBSan is off for these two files (ASan stays on).
  target_compile_options(wrinkles_imgui_backends PRIVATE -fno-sanitize=undefined)
else()
  set(WRINKLES_HAVE_VIEWER OFF)
  message(WARNING "Dear ImGui's GLFW/OpenGL3 backend sources are not in ${WRINKLES_IMGUI_BACKENDS} "
                  "(libimgui-dev installs them; a dpkg path-exclude of /usr/share/doc drops them): "
                  "building without `wrinkles view`")
endif()

# --- tools: the command-line tool ----------------------------------------------------------------
add_executable(wrinkles
  tools/main.cpp
  tools/example.cpp
  tools/composite.cpp
  tools/inspect.cpp
  tools/weights.cpp
  tools/render.cpp
  tools/demo.cpp
  tools/demo_scenes.cpp
  tools/label.cpp
)
find_package(CLI11 CONFIG REQUIRED)
target_link_libraries(wrinkles PRIVATE wrinkles::core wrinkles::io wrinkles::gl PkgConfig::GLFW PkgConfig::STB nlohmann_json::nlohmann_json
  CLI11::CLI11 wrinkles_warnings)
if(WRINKLES_HAVE_VIEWER)
  target_sources(wrinkles PRIVATE viewer/viewer.cpp)
  target_link_libraries(wrinkles PRIVATE wrinkles_imgui_backends)
  target_compile_definitions(wrinkles PRIVATE WRINKLES_HAVE_VIEWER=1)
endif()

if(WRINKLES_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WRINKLES_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(WRINKLES_FUZZ)
  add_subdirectory(fuzz)
endif()
