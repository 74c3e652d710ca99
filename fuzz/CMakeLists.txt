# Fuzz targets (clang's libFuzzer). Configure with CXX=clang++ -DWRINKLES_FUZZ=ON; scripts/test.sh
# runs each for a bounded time from its seed corpus.
add_executable(topology_fuzz topology_fuzz.cpp)
target_link_libraries(topology_fuzz PRIVATE wrinkles::core)
target_link_options(topology_fuzz PRIVATE -fsanitize=fuzzer)
add_executable(make_topology_seeds make_topology_seeds.cpp)
target_link_libraries(make_topology_seeds PRIVATE wrinkles::core)

if(NOT WRINKLES_HAVE_IO)
  return()
endif()
add_executable(png_fuzz png_fuzz.cpp)
target_link_libraries(png_fuzz PRIVATE wrinkles::io)
target_link_options(png_fuzz PRIVATE -fsanitize=fuzzer)

add_executable(gltf_fuzz gltf_fuzz.cpp)
target_link_libraries(gltf_fuzz PRIVATE wrinkles::io)
target_link_options(gltf_fuzz PRIVATE -fsanitize=fuzzer)

add_executable(rig_fuzz rig_fuzz.cpp)
target_link_libraries(rig_fuzz PRIVATE wrinkles::io)
target_link_options(rig_fuzz PRIVATE -fsanitize=fuzzer)

add_executable(capture_fuzz capture_fuzz.cpp)
target_link_libraries(capture_fuzz PRIVATE wrinkles::io)
target_link_options(capture_fuzz PRIVATE -fsanitize=fuzzer)
