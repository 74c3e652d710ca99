# An engine-like consumer of an installed wrinkles (docs/engine.md, "Building against it"):
#   cmake -S examples/consumer -B build/consumer -DCMAKE_PREFIX_PATH=/where/wrinkles/is/installed
cmake_minimum_required(VERSION 3.25)
project(wrinkles_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(wrinkles 0.1 REQUIRED COMPONENTS core)
message(STATUS "wrinkles shaders: ${wrinkles_SHADER_DIR}")
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE wrinkles::core)
