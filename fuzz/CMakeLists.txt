# Fuzz targets (clang's libFuzzer). Configure with CXX=clang++ -DWRINKLES_FUZZ=ON; scripts/test.sh
# runs each for a bounded time from its seed corpus.
function(wrinkles_fuzz_target name library)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${library})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

wrinkles_fuzz_target(topology_fuzz wrinkles::core)
target_include_directories(topology_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/src/core)  # layout.h: the checksum
add_executable(make_topology_seeds make_topology_seeds.cpp)
target_link_libraries(make_topology_seeds PRIVATE wrinkles::core)

if(NOT WRINKLES_HAVE_IO)
  return()
endif()
foreach(target png_fuzz gltf_fuzz rig_fuzz capture_fuzz)
  wrinkles_fuzz_target(${target} wrinkles::io)
endforeach()

# The command-line tool's file readers and numbers, in-process (fuzz/cli_fuzz.cpp).
if(TARGET wrinkles_tool_commands)
  wrinkles_fuzz_target(cli_fuzz wrinkles_tool_commands)
  target_compile_definitions(cli_fuzz PRIVATE WRINKLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
