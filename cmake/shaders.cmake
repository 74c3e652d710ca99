# Shaders for other APIs (the embedding contract, docs/architecture.md): every pipeline shader as a self-contained file for Vulkan
# (includes expanded; glslangValidator -V defines VULKAN, which switches the binding model in
# wrinkles_gpu.h), and the GLSL function library translated by spirv-cross to HLSL and MSL. Installed
# under share/wrinkles/shaders/; tests/CMakeLists.txt checks them (scripts/check_shaders.sh).
set(WRINKLES_SHADER_OUT ${CMAKE_CURRENT_BINARY_DIR}/shaders)
set(WRINKLES_SHADER_DIRS "${CMAKE_CURRENT_SOURCE_DIR}/shaders/gl;${CMAKE_CURRENT_SOURCE_DIR}/shaders;${CMAKE_CURRENT_SOURCE_DIR}/include/wrinkles;${CMAKE_CURRENT_SOURCE_DIR}/include/wrinkles/gl")
# The GL layer's own include expander (src/gl/shader_include.cpp), as a build tool: one expander for
# the shaders the GL layer compiles and the ones exported here. It needs no GL; in a cross build it
# runs through CMAKE_CROSSCOMPILING_EMULATOR (the aarch64 toolchain's qemu).
add_executable(wrinkles_expand_shader src/gl/expand_shader_main.cpp src/gl/shader_include.cpp)
target_compile_features(wrinkles_expand_shader PRIVATE cxx_std_20)
set(WRINKLES_VULKAN_SHADERS "")
foreach(shader IN LISTS WRINKLES_PIPELINE_SHADERS)
  get_filename_component(name ${shader} NAME)
  set(out ${WRINKLES_SHADER_OUT}/vulkan/${name})
  add_custom_command(OUTPUT ${out}
    COMMAND wrinkles_expand_shader ${shader} ${out} ${WRINKLES_SHADER_DIRS}
    DEPENDS ${shader} ${WRINKLES_PIPELINE_INCLUDES} ${WRINKLES_SHADER_LIBRARY} wrinkles_expand_shader
    VERBATIM)
  list(APPEND WRINKLES_VULKAN_SHADERS ${out})
endforeach()

find_program(WRINKLES_GLSLANG glslangValidator)
find_program(WRINKLES_SPIRV_CROSS spirv-cross)
find_program(WRINKLES_SPIRV_VAL spirv-val)
set(WRINKLES_TRANSLATED_LIBRARY "")
if(WRINKLES_GLSLANG AND WRINKLES_SPIRV_CROSS)
  # The library's functions, kept by a fragment shader that calls each of them.
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/shaders/wrinkles_library.frag)
  set(spv ${WRINKLES_SHADER_OUT}/wrinkles_library.spv)
  add_custom_command(OUTPUT ${spv} ${WRINKLES_SHADER_OUT}/hlsl/wrinkles.hlsl ${WRINKLES_SHADER_OUT}/msl/wrinkles.metal
    COMMAND ${CMAKE_COMMAND} -E make_directory ${WRINKLES_SHADER_OUT}/hlsl ${WRINKLES_SHADER_OUT}/msl
    COMMAND ${WRINKLES_GLSLANG} -V --target-env vulkan1.1 -I${CMAKE_CURRENT_SOURCE_DIR}/shaders
            -I${CMAKE_CURRENT_SOURCE_DIR}/include/wrinkles ${source} -o ${spv}
    COMMAND ${WRINKLES_SPIRV_CROSS} --hlsl --shader-model 50 ${spv} --output ${WRINKLES_SHADER_OUT}/hlsl/wrinkles.hlsl
    COMMAND ${WRINKLES_SPIRV_CROSS} --msl ${spv} --output ${WRINKLES_SHADER_OUT}/msl/wrinkles.metal
    DEPENDS ${source} ${WRINKLES_SHADER_LIBRARY}
    COMMENT "Translating the GLSL function library to HLSL and MSL (spirv-cross)" VERBATIM)
  set(WRINKLES_TRANSLATED_LIBRARY ${WRINKLES_SHADER_OUT}/hlsl/wrinkles.hlsl ${WRINKLES_SHADER_OUT}/msl/wrinkles.metal)
else()
  wrinkles_skip("the HLSL and MSL function library" "glslangValidator or spirv-cross not found (glslang-tools, spirv-cross)")
endif()
# The compute pipeline as SPIR-V (what wrinkles::vk embeds), and translated by spirv-cross to HLSL
# (Shader Model 5.1: its register spaces carry the Vulkan sets) and MSL (2.0), installed for hosts on
# D3D and Metal. scripts/check_hlsl.sh compiles the HLSL back with glslang and runs it on Vulkan.
set(WRINKLES_COMPUTE_SHADERS face_weights gather_weights face_weights_compact gather_weights_compact strain_edge strain_faces strain_gather strain_finish
    strain_directional strain_directional_gather)
set(WRINKLES_COMPUTE_SPIRV "")
set(WRINKLES_COMPUTE_TRANSLATED "")
# wrinkles_compute_shader(NAME SOURCE [MSL] [DEFINES...]): SOURCE (shaders/vulkan/SOURCE.comp)
# compiled with the defines to spirv/NAME.comp.spv, and translated to hlsl/NAME.comp.hlsl and, with
# MSL, to msl/NAME.comp.metal.
function(wrinkles_compute_shader name source msl)
  set(spv ${WRINKLES_SHADER_OUT}/spirv/${name}.comp.spv)
  set(defines "")
  foreach(d IN LISTS ARGN)
    list(APPEND defines -D${d})
  endforeach()
  add_custom_command(OUTPUT ${spv}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${WRINKLES_SHADER_OUT}/spirv
    COMMAND ${WRINKLES_GLSLANG} -V --target-env vulkan1.1 --quiet ${defines} ${WRINKLES_SHADER_OUT}/vulkan/${source}.comp -o ${spv}
    DEPENDS ${WRINKLES_SHADER_OUT}/vulkan/${source}.comp VERBATIM)
  set(spirv ${WRINKLES_COMPUTE_SPIRV} ${spv})
  set(translated ${WRINKLES_COMPUTE_TRANSLATED})
  if(WRINKLES_SPIRV_CROSS)
    set(hlsl ${WRINKLES_SHADER_OUT}/hlsl/${name}.comp.hlsl)
    set(outputs ${hlsl})
    set(commands COMMAND ${WRINKLES_SPIRV_CROSS} --hlsl --shader-model 51 ${spv} --output ${hlsl})
    if(msl)
      set(metal ${WRINKLES_SHADER_OUT}/msl/${name}.comp.metal)
      list(APPEND outputs ${metal})
      list(APPEND commands COMMAND ${WRINKLES_SPIRV_CROSS} --msl --msl-version 20000 ${spv} --output ${metal})
    endif()
    add_custom_command(OUTPUT ${outputs}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${WRINKLES_SHADER_OUT}/hlsl ${WRINKLES_SHADER_OUT}/msl
      ${commands}
      DEPENDS ${spv} VERBATIM)
    list(APPEND translated ${outputs})
  endif()
  set(WRINKLES_COMPUTE_SPIRV ${spirv} PARENT_SCOPE)
  set(WRINKLES_COMPUTE_TRANSLATED ${translated} PARENT_SCOPE)
endfunction()
if(WRINKLES_GLSLANG)
  foreach(name IN LISTS WRINKLES_COMPUTE_SHADERS)
    wrinkles_compute_shader(${name} ${name} ON)
  endforeach()
  # The deformation twice: in double (needs shaderFloat64 on Vulkan, doubles on D3D; Metal has none),
  # and in float for hosts without 64-bit floats.
  wrinkles_compute_shader(deform deform OFF)
  wrinkles_compute_shader(deform_float deform ON WR_DEFORM_FLOAT)
endif()

# Part of the default build at the top level; in a parent project, built when asked for (or installed).
if(PROJECT_IS_TOP_LEVEL)
  set(WRINKLES_SHADERS_ALL ALL)
else()
  set(WRINKLES_SHADERS_ALL "")
endif()
add_custom_target(wrinkles_shaders ${WRINKLES_SHADERS_ALL} DEPENDS ${WRINKLES_VULKAN_SHADERS} ${WRINKLES_TRANSLATED_LIBRARY}
  ${WRINKLES_COMPUTE_SPIRV} ${WRINKLES_COMPUTE_TRANSLATED})

if(WRINKLES_INSTALL)
  install(FILES ${WRINKLES_VULKAN_SHADERS} DESTINATION ${CMAKE_INSTALL_DATADIR}/wrinkles/shaders/vulkan)
  if(WRINKLES_TRANSLATED_LIBRARY)
    install(FILES ${WRINKLES_SHADER_OUT}/hlsl/wrinkles.hlsl DESTINATION ${CMAKE_INSTALL_DATADIR}/wrinkles/shaders/hlsl)
    install(FILES ${WRINKLES_SHADER_OUT}/msl/wrinkles.metal DESTINATION ${CMAKE_INSTALL_DATADIR}/wrinkles/shaders/msl)
  endif()
  install(FILES ${WRINKLES_COMPUTE_SPIRV} DESTINATION ${CMAKE_INSTALL_DATADIR}/wrinkles/shaders/spirv)
  foreach(file IN LISTS WRINKLES_COMPUTE_TRANSLATED)
    get_filename_component(dir ${file} DIRECTORY)
    get_filename_component(dir ${dir} NAME)
    install(FILES ${file} DESTINATION ${CMAKE_INSTALL_DATADIR}/wrinkles/shaders/${dir})
  endforeach()
endif()
