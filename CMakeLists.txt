cmake_minimum_required(VERSION 3.25)
# The version is given to project() only at the top level: there CMake also records it as
# CMAKE_PROJECT_VERSION, which inside a parent would be a cache entry of the parent's.
set(WRINKLES_VERSION 0.1.0)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(wrinkles VERSION ${WRINKLES_VERSION} LANGUAGES CXX)
else()
  project(wrinkles LANGUAGES CXX)
  set(PROJECT_VERSION ${WRINKLES_VERSION})
endif()

# Options are prefixed with the project name.
option(WRINKLES_WERROR "Treat compiler warnings as errors" OFF)
option(WRINKLES_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(WRINKLES_TSAN "Build with ThreadSanitizer (scripts/test.sh runs the core's tests so)" OFF)
# Tests and benchmarks are built by default only when this is the top-level project (not inside an
# engine's build through add_subdirectory).
option(WRINKLES_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(WRINKLES_BUILD_BENCH "Build wrinkles_bench (Google Benchmark)" ${PROJECT_IS_TOP_LEVEL})
option(WRINKLES_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
# The parts above the core: each is built when its dependencies are found, and skipped with one message
# when not; set one OFF to skip it anyway (an engine that only wants the core: all three OFF).
# Inside a parent project (add_subdirectory) only the core is built unless asked: the parent's cache
# then gets this project's options and meshoptimizer's location, nothing else (docs/engine.md, "Embedding the source tree").
option(WRINKLES_BUILD_IO "Build wrinkles::io (glTF, images, rigs)" ${PROJECT_IS_TOP_LEVEL})
option(WRINKLES_BUILD_GL "Build wrinkles::gl (the OpenGL 4.5 backend)" ${PROJECT_IS_TOP_LEVEL})
option(WRINKLES_BUILD_TOOLS "Build the wrinkles command-line tool (and its viewer)" ${PROJECT_IS_TOP_LEVEL})
# The Python module (pybind11, for the system python3) and the Blender add-on that imports it; off in
# the sanitizer and fuzz builds (an instrumented module would need the sanitizer preloaded into Python).
if(WRINKLES_SANITIZE OR WRINKLES_TSAN OR WRINKLES_FUZZ)
  set(wrinkles_python_default OFF)
else()
  set(wrinkles_python_default ${PROJECT_IS_TOP_LEVEL})
endif()
option(WRINKLES_BUILD_PYTHON "Build the Python module `wrinkles` and the Blender add-on (needs wrinkles::io and pybind11)" ${wrinkles_python_default})
option(WRINKLES_BUILD_VULKAN "Build wrinkles::vk (the compute pipeline on Vulkan; needs libvulkan-dev and glslang)" ${PROJECT_IS_TOP_LEVEL})
option(WRINKLES_INSTALL "Generate install rules (headers, libraries, CMake package, pkg-config, shaders)" ${PROJECT_IS_TOP_LEVEL})

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)  # a parent project's choice is its own
endif()

find_package(Threads REQUIRED)
find_package(meshoptimizer REQUIRED)
if(WRINKLES_INSTALL)
  include(GNUInstallDirs)  # its CMAKE_INSTALL_* cache entries only where install rules are made
endif()

# Warnings for every target of this project, applied through an interface target (kept out of the
# installed package: $<BUILD_INTERFACE:...>).
# Compiler-specific flags go through generator expressions, so another compiler (MSVC, say) gets its
# own spelling or none.
set(WRINKLES_GNU_LIKE "$<CXX_COMPILER_ID:GNU,Clang,AppleClang>")
set(WRINKLES_MSVC "$<CXX_COMPILER_ID:MSVC>")
add_library(wrinkles_warnings INTERFACE)
target_compile_options(wrinkles_warnings INTERFACE
  $<${WRINKLES_GNU_LIKE}:-Wall -Wextra -Wshadow -Wpedantic -Wconversion -Wno-sign-conversion>
  $<${WRINKLES_MSVC}:/W4>)
if(WRINKLES_WERROR)
  target_compile_options(wrinkles_warnings INTERFACE $<${WRINKLES_GNU_LIKE}:-Werror> $<${WRINKLES_MSVC}:/WX>)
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
if(WRINKLES_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Links a pkg-config imported target privately: while building, the target; in the installed
# package, PkgConfig::wrinkles_dep_MODULE, which wrinklesConfig.cmake finds through pkg-config.
function(wrinkles_link_pkg target pkg_target module)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:${pkg_target}>)
  target_link_libraries(${target} INTERFACE $<INSTALL_INTERFACE:$<LINK_ONLY:PkgConfig::wrinkles_dep_${module}>>)
endfunction()

# Says once why a part is skipped.
function(wrinkles_skip part reason)
  message(STATUS "wrinkles: skipping ${part}: ${reason}")
endfunction()

# --- core: math on caller-owned buffers; no GPU, no files, no exceptions ------------------------
# Needs a C++20 compiler, CMake and meshoptimizer, nothing else (the embedding contract, docs/architecture.md).
add_library(wrinkles_core
  src/core/contract.cpp
  src/core/welding.cpp
  src/core/topology.cpp
  src/core/topology_io.cpp
  src/core/weights.cpp
  src/core/strain.cpp
  src/core/thread_pool.cpp
  src/core/kernels.cpp
  src/core/curves.cpp
  src/core/composite.cpp
  src/core/gpu_data.cpp
)
add_library(wrinkles::core ALIAS wrinkles_core)
set_target_properties(wrinkles_core PROPERTIES EXPORT_NAME core)
target_include_directories(wrinkles_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# No FMA contraction: the portable and AVX2 kernels must round alike (src/core/kernels.h).
target_compile_options(wrinkles_core PRIVATE $<${WRINKLES_GNU_LIKE}:-ffp-contract=off -fno-math-errno -fno-trapping-math>
                                             $<${WRINKLES_MSVC}:/fp:precise>)
# A usage requirement: a consumer compiles the public headers at C++20 or later.
target_compile_features(wrinkles_core PUBLIC cxx_std_20)
target_link_libraries(wrinkles_core
  PUBLIC Threads::Threads
  PRIVATE meshoptimizer::meshoptimizer $<BUILD_INTERFACE:wrinkles_warnings>)
set(WRINKLES_INSTALLED_TARGETS wrinkles_core)

# The test oracle (the definition restated the slow, obvious way) and the demo's procedural meshes and maps:
# used by the tests, benchmarks and the tool, not part of the installed library.
add_library(wrinkles_reference STATIC src/reference/reference.cpp)
target_include_directories(wrinkles_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/reference)
target_link_libraries(wrinkles_reference PUBLIC wrinkles_core PRIVATE wrinkles_warnings)
add_library(wrinkles_procedural STATIC src/procedural/procedural.cpp src/procedural/procedural_maps.cpp)
target_include_directories(wrinkles_procedural PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/procedural)
target_link_libraries(wrinkles_procedural PUBLIC wrinkles_core PRIVATE wrinkles_warnings)
if(NOT PROJECT_IS_TOP_LEVEL)
  set_target_properties(wrinkles_reference wrinkles_procedural PROPERTIES EXCLUDE_FROM_ALL ON)
endif()

# --- io: files (glTF, PNG, JPEG, rigs); untrusted data is validated here ---------------------------
set(WRINKLES_HAVE_IO OFF)
if(WRINKLES_BUILD_IO)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(STB QUIET IMPORTED_TARGET stb)
  endif()
  find_package(PNG QUIET)
  find_package(TinyGLTF QUIET)
  find_package(draco QUIET)
  find_package(nlohmann_json QUIET)
  find_package(glm CONFIG QUIET)
  set(missing "")
  foreach(dep STB PNG TinyGLTF draco nlohmann_json glm)
    if(NOT ${dep}_FOUND)
      list(APPEND missing ${dep})
    endif()
  endforeach()
  if(missing)
    wrinkles_skip("wrinkles::io (and gl, tools)" "not found: ${missing} (scripts/install-deps.sh installs them)")
  else()
    set(WRINKLES_HAVE_IO ON)
  endif()
endif()
if(WRINKLES_HAVE_IO)
  add_library(wrinkles_io
    src/io/png.cpp
    src/io/image.cpp
    src/io/atomic_file.cpp
    src/io/gltf.cpp
    src/io/gltf_extensions.cpp
    src/io/gltf_draco.cpp
    src/io/gltf_pose.cpp
    src/io/transform.cpp
    src/io/instance.cpp
    src/io/rig.cpp
    src/io/capture.cpp
    src/io/gltf_write.cpp
  )
  add_library(wrinkles::io ALIAS wrinkles_io)
  set_target_properties(wrinkles_io PROPERTIES EXPORT_NAME io)
  target_link_libraries(wrinkles_io PUBLIC wrinkles::core PRIVATE PNG::PNG TinyGLTF::TinyGLTF meshoptimizer::meshoptimizer
    draco::draco $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:glm::glm> $<BUILD_INTERFACE:wrinkles_warnings>)
  wrinkles_link_pkg(wrinkles_io PkgConfig::STB stb)
  list(APPEND WRINKLES_INSTALLED_TARGETS wrinkles_io)
endif()

# --- gl: the OpenGL 4.5 backend (EGL headless, or a window's context); shaders embedded ------------
set(WRINKLES_HAVE_GL OFF)
if(WRINKLES_BUILD_GL)
  find_package(PkgConfig QUIET)
  find_package(glm CONFIG QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(EPOXY QUIET IMPORTED_TARGET epoxy)
    pkg_check_modules(GLFW QUIET IMPORTED_TARGET glfw3)
  endif()
  if(EPOXY_FOUND AND GLFW_FOUND AND glm_FOUND)
    set(WRINKLES_HAVE_GL ON)
  else()
    wrinkles_skip("wrinkles::gl (and tools)" "epoxy, glfw3 (pkg-config) or glm not found (scripts/install-deps.sh installs them)")
  endif()
endif()
set(WRINKLES_SHADER_LIBRARY
  ${CMAKE_CURRENT_SOURCE_DIR}/include/wrinkles/wrinkles_shared.h
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/wrinkles.glsl)
set(WRINKLES_GPU_LAYOUT_HEADERS
  ${CMAKE_CURRENT_SOURCE_DIR}/include/wrinkles/gl/wrinkles_gpu.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/wrinkles/gl/gpu_types.h)
set(WRINKLES_PIPELINE_INCLUDES
  ${CMAKE_CURRENT_SOURCE_DIR}/include/wrinkles/gl/wrinkles_gpu.h
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/common.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/deform.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/frame.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/gather_weights.glsl
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/vertex_weight.glsl)
set(WRINKLES_PIPELINE_SHADERS
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/deform.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/face_weights.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/gather_weights.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/face_weights_compact.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/gather_weights_compact.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/strain_edge.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/strain_faces.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/strain_gather.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/strain_finish.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/strain_directional.comp
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/strain_directional_gather.comp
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
  ${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl/blend_check.comp)
set(WRINKLES_SHADER_FILES ${WRINKLES_SHADER_LIBRARY} ${WRINKLES_PIPELINE_INCLUDES} ${WRINKLES_PIPELINE_SHADERS})
if(WRINKLES_HAVE_GL)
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
    src/gl/texture.cpp
    src/gl/render_target.cpp
    src/gl/state_guard.cpp
    src/gl/gl_errors.cpp
    src/gl/camera.cpp
    src/gl/blur_taps.cpp
    src/gl/window.cpp
    src/gl/shader_include.cpp
    ${WRINKLES_EMBEDDED_SHADERS}
  )
  add_library(wrinkles::gl ALIAS wrinkles_gl)
  set_target_properties(wrinkles_gl PROPERTIES EXPORT_NAME gl)
  target_include_directories(wrinkles_gl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/gl)
  # The GL layer takes core types only: no io, so linking it brings no glTF, Draco or PNG library.
  target_link_libraries(wrinkles_gl PUBLIC wrinkles::core PRIVATE $<BUILD_INTERFACE:glm::glm> $<BUILD_INTERFACE:wrinkles_warnings>)
  wrinkles_link_pkg(wrinkles_gl PkgConfig::EPOXY epoxy)
  wrinkles_link_pkg(wrinkles_gl PkgConfig::GLFW glfw3)
  list(APPEND WRINKLES_INSTALLED_TARGETS wrinkles_gl)
endif()

# The application layer (src/app, not installed): a glTF or rig file as a character (its parts, maps
# and settings: wrinkles_character, on io alone, for the tool, the viewer and the Python module), and
# characters on the GPU (wrinkles_app, io and gl), for the tool, the viewer, the tests and the benchmarks.
if(WRINKLES_HAVE_IO)
  add_library(wrinkles_character STATIC src/app/character.cpp)
  target_include_directories(wrinkles_character PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/io)
  target_link_libraries(wrinkles_character PUBLIC wrinkles::io PRIVATE wrinkles_procedural wrinkles_warnings)
  if(NOT PROJECT_IS_TOP_LEVEL)
    set_target_properties(wrinkles_character PROPERTIES EXCLUDE_FROM_ALL ON)
  endif()
endif()
if(WRINKLES_HAVE_GL AND WRINKLES_HAVE_IO)
  add_library(wrinkles_app STATIC src/app/mesh_data.cpp src/app/character_gpu.cpp)
  target_include_directories(wrinkles_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/app)
  target_link_libraries(wrinkles_app PUBLIC wrinkles::gl wrinkles::io wrinkles_character PRIVATE PkgConfig::EPOXY glm::glm wrinkles_warnings)
endif()

# The shaders for other APIs are a product of the install and the tests (they find glslang and
# spirv-cross); a parent that neither installs nor tests wrinkles skips them.
if(PROJECT_IS_TOP_LEVEL OR WRINKLES_INSTALL)
  include(cmake/shaders.cmake)
endif()

# --- vk: the compute pipeline on Vulkan 1.1 (its SPIR-V compiled from the GLSL at build time) -------
set(WRINKLES_HAVE_VULKAN OFF)
if(WRINKLES_BUILD_VULKAN)
  find_package(Vulkan QUIET)
  if(Vulkan_FOUND AND WRINKLES_COMPUTE_SPIRV)
    set(WRINKLES_HAVE_VULKAN ON)
  else()
    wrinkles_skip("wrinkles::vk" "Vulkan headers and loader (libvulkan-dev) or glslangValidator (glslang-tools) not found")
  endif()
endif()
if(WRINKLES_HAVE_VULKAN)
  set(WRINKLES_VK_EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/generated/vk_spirv.cpp)
  add_custom_command(OUTPUT ${WRINKLES_VK_EMBEDDED}
    COMMAND ${CMAKE_COMMAND} "-DOUT=${WRINKLES_VK_EMBEDDED}" "-DFILES=${WRINKLES_COMPUTE_SPIRV}"
            -DNAMESPACE=wr::vk::built -DARRAY=kShaders "-DSUFFIX=\\.spv"
            "-DWHAT=the pipeline's compute shaders" -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
    DEPENDS ${WRINKLES_COMPUTE_SPIRV} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake ${CMAKE_CURRENT_SOURCE_DIR}/src/embedded_files.h
    COMMENT "Embedding the compute pipeline's SPIR-V" VERBATIM)
  add_library(wrinkles_vk src/vk/compute.cpp ${WRINKLES_VK_EMBEDDED})
  add_library(wrinkles::vk ALIAS wrinkles_vk)
  set_target_properties(wrinkles_vk PROPERTIES EXPORT_NAME vk)
  target_link_libraries(wrinkles_vk PUBLIC wrinkles::core Vulkan::Vulkan PRIVATE $<BUILD_INTERFACE:wrinkles_warnings>)
  if(NOT PROJECT_IS_TOP_LEVEL)
    set_target_properties(wrinkles_vk PROPERTIES EXCLUDE_FROM_ALL ON)
  endif()
  list(APPEND WRINKLES_INSTALLED_TARGETS wrinkles_vk)
endif()

# --- tools: the command-line tool, and the viewer (Dear ImGui) inside it ---------------------------
set(WRINKLES_HAVE_TOOLS OFF)
set(WRINKLES_HAVE_VIEWER OFF)
if(WRINKLES_BUILD_TOOLS AND TARGET wrinkles_app)
  find_package(CLI11 CONFIG QUIET)
  if(CLI11_FOUND)
    set(WRINKLES_HAVE_TOOLS ON)
  else()
    wrinkles_skip("the wrinkles tool" "CLI11 not found (libcli11-dev)")
  endif()
elseif(WRINKLES_BUILD_TOOLS)
  wrinkles_skip("the wrinkles tool" "it needs wrinkles::io and wrinkles::gl")
endif()
if(WRINKLES_HAVE_TOOLS)
  # Debian's libimgui-dev: the library, and its GLFW / OpenGL 3 backends, which Debian ships as
  # sources in the package's examples folder and which are compiled from there.
  pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
  set(WRINKLES_IMGUI_BACKENDS /usr/share/doc/libimgui-dev/examples/backends CACHE PATH "Dear ImGui backend sources")
  # Minimal Debian images may drop /usr/share/doc (dpkg path-exclude): then the tool is built without
  # `wrinkles view`, which says so when run.
  if(IMGUI_FOUND AND EXISTS ${WRINKLES_IMGUI_BACKENDS}/imgui_impl_glfw.cpp
     AND EXISTS ${WRINKLES_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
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
    message(WARNING "Dear ImGui (libimgui-dev) or its GLFW/OpenGL3 backend sources in ${WRINKLES_IMGUI_BACKENDS} "
                    "are missing (a dpkg path-exclude of /usr/share/doc drops the sources): "
                    "building without `wrinkles view`")
  endif()

  # The demo's face (made and baked in Blender by assets/blender/make_face.py, committed) is embedded
  # in the tool, so `wrinkles demo` writes it out wherever the tool is installed.
  file(GLOB WRINKLES_FACE_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/assets/blender/face/*)
  set(WRINKLES_FACE_EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/generated/demo_face.cpp)
  add_custom_command(OUTPUT ${WRINKLES_FACE_EMBEDDED}
    COMMAND ${CMAKE_COMMAND} "-DOUT=${WRINKLES_FACE_EMBEDDED}" "-DFILES=${WRINKLES_FACE_FILES}"
            -DNAMESPACE=wr::tools::built -DARRAY=kDemoFace
            "-DWHAT=assets/blender/face (the demo's face)" -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
    DEPENDS ${WRINKLES_FACE_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake ${CMAKE_CURRENT_SOURCE_DIR}/src/embedded_files.h
    COMMENT "Embedding the demo's face" VERBATIM)
  # The demo's scenes as files (the tool's `demo` and the tests write them).
  add_library(wrinkles_demo_scenes STATIC tools/demo_scenes.cpp ${WRINKLES_FACE_EMBEDDED})
  target_link_libraries(wrinkles_demo_scenes PUBLIC wrinkles::core wrinkles::io wrinkles_procedural PRIVATE wrinkles_warnings)

  # The subcommands (every tools/*.cpp but main.cpp) are a library of their own, linked by the tool
  # and by the command-line fuzz target (fuzz/cli_fuzz.cpp).
  add_library(wrinkles_tool_commands STATIC
    tools/example.cpp
    tools/composite.cpp
    tools/inspect.cpp
    tools/weights.cpp
    tools/render.cpp
    tools/demo.cpp
    tools/label.cpp
    tools/rig.cpp
    tools/strain_plot.cpp
    viewer/view_command.cpp
  )
  target_link_libraries(wrinkles_tool_commands PUBLIC wrinkles::core wrinkles::io wrinkles::gl wrinkles_app wrinkles_procedural wrinkles_demo_scenes PkgConfig::EPOXY
    PkgConfig::GLFW PkgConfig::STB nlohmann_json::nlohmann_json CLI11::CLI11 PRIVATE wrinkles_warnings)
  # The viewer is the tool's `view` subcommand: it shares the tool's command-line pieces (args.h,
  # cli.h) and the demo scenes, and main.cpp dispatches to it; both folders are the tool layer.
  target_include_directories(wrinkles_tool_commands PUBLIC tools viewer PRIVATE src/io)  # text.h: UTF-8 checks
  if(WRINKLES_HAVE_VULKAN)  # `weights --device vulkan`
    target_link_libraries(wrinkles_tool_commands PUBLIC wrinkles::vk)
    target_compile_definitions(wrinkles_tool_commands PRIVATE WRINKLES_HAVE_VULKAN=1)
  endif()
  # The target is wrinkles_cli (a parent project may well own a target called `wrinkles`); the
  # program it makes is `wrinkles`.
  add_executable(wrinkles_cli tools/main.cpp)
  set_target_properties(wrinkles_cli PROPERTIES OUTPUT_NAME wrinkles)
  target_link_libraries(wrinkles_cli PRIVATE wrinkles_tool_commands wrinkles_warnings)
  target_compile_definitions(wrinkles_cli PRIVATE WRINKLES_VERSION_STRING="${WRINKLES_VERSION}")
  if(WRINKLES_HAVE_VIEWER)
    target_sources(wrinkles_cli PRIVATE viewer/viewer.cpp)
    target_link_libraries(wrinkles_cli PRIVATE wrinkles_imgui_backends)
    target_compile_definitions(wrinkles_cli PRIVATE WRINKLES_HAVE_VIEWER=1)
  endif()
endif()

# --- python: `import wrinkles` (pybind11) and the Blender add-on ----------------------------------
set(WRINKLES_HAVE_PYTHON OFF)
if(WRINKLES_BUILD_PYTHON AND WRINKLES_HAVE_IO)
  # The system Python, which Debian's Blender runs too, unless the caller names one (a pyenv or venv
  # python3 found first on PATH would build a module that Blender cannot import).
  if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(WRINKLES_HAVE_PYTHON ON)
    if(WRINKLES_BUILD_TESTS)
      enable_testing()  # before the folder that adds the Python tests
    endif()
    add_subdirectory(python)
    add_subdirectory(blender)
  else()
    wrinkles_skip("the Python module" "Python 3 development files or pybind11 not found (python3-dev, pybind11-dev)")
  endif()
elseif(WRINKLES_BUILD_PYTHON)
  wrinkles_skip("the Python module" "it needs wrinkles::io")
endif()

# --- install: headers, static libraries, the CMake package, pkg-config, shaders -------------------
if(WRINKLES_INSTALL)
  include(CMakePackageConfigHelpers)
  install(TARGETS ${WRINKLES_INSTALLED_TARGETS} EXPORT wrinklesTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/wrinkles DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.h" PATTERN "io" EXCLUDE PATTERN "gl" EXCLUDE PATTERN "vk" EXCLUDE)
  if(WRINKLES_HAVE_VULKAN)
    install(DIRECTORY include/wrinkles/vk DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/wrinkles)
  endif()
  if(WRINKLES_HAVE_IO)
    install(DIRECTORY include/wrinkles/io DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/wrinkles)
  endif()
  if(WRINKLES_HAVE_GL)
    install(DIRECTORY include/wrinkles/gl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/wrinkles)
  else()
    # The GPU data layout (binding points, std430 structs) without the GL backend: what a Vulkan, D3D
    # or Metal host needs beside the shaders.
    install(FILES ${WRINKLES_GPU_LAYOUT_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/wrinkles/gl)
  endif()
  set(WRINKLES_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/wrinkles)
  set(WRINKLES_SHADER_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/wrinkles/shaders)
  install(EXPORT wrinklesTargets NAMESPACE wrinkles:: DESTINATION ${WRINKLES_PACKAGE_DIR})
  configure_package_config_file(cmake/wrinklesConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/wrinklesConfig.cmake
                                INSTALL_DESTINATION ${WRINKLES_PACKAGE_DIR} PATH_VARS WRINKLES_SHADER_INSTALL_DIR)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/wrinklesConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/wrinklesConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/wrinklesConfigVersion.cmake
          DESTINATION ${WRINKLES_PACKAGE_DIR})
  file(RELATIVE_PATH WRINKLES_PC_TO_PREFIX "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
  configure_file(cmake/wrinkles.pc.in ${CMAKE_CURRENT_BINARY_DIR}/wrinkles.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/wrinkles.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
  foreach(part io gl)
    string(TOUPPER ${part} PART)
    if(WRINKLES_HAVE_${PART})
      configure_file(cmake/wrinkles-${part}.pc.in ${CMAKE_CURRENT_BINARY_DIR}/wrinkles-${part}.pc @ONLY)
      install(FILES ${CMAKE_CURRENT_BINARY_DIR}/wrinkles-${part}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
    endif()
  endforeach()
  # The GLSL function library as it is, for a renderer to include, and the GPU layout header its
  # pipeline shaders share with C++.
  install(FILES ${WRINKLES_SHADER_LIBRARY} ${CMAKE_CURRENT_SOURCE_DIR}/include/wrinkles/gl/wrinkles_gpu.h
          DESTINATION ${WRINKLES_SHADER_INSTALL_DIR})
  if(WRINKLES_HAVE_TOOLS)
    install(TARGETS wrinkles_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endif()

if(WRINKLES_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  # examples/vulkan: a host of the GPU data contract on its own Vulkan code, run on lavapipe with the
  # validation layer (any message it prints fails the test).
  if(WRINKLES_HAVE_VULKAN)
    add_subdirectory(examples/vulkan)
    add_dependencies(wrinkles_vulkan_example wrinkles_shaders)
    add_test(NAME example.vulkan COMMAND wrinkles_vulkan_example ${WRINKLES_SHADER_OUT}/spirv)
    set_tests_properties(example.vulkan PROPERTIES
      ENVIRONMENT "VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation;ASAN_OPTIONS=detect_leaks=0:abort_on_error=1"
      PASS_REGULAR_EXPRESSION "0 differ from the CPU core" FAIL_REGULAR_EXPRESSION "Validation (Error|Warning)")
  endif()
endif()
if(WRINKLES_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(WRINKLES_FUZZ)
  add_subdirectory(fuzz)
endif()
