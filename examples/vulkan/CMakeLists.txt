# A Vulkan host of the GPU data contract: in the source tree (the top-level CMakeLists.txt adds it
# and CI runs it on lavapipe), or on its own against the installed package:
#   cmake -S examples/vulkan -B build-example -DCMAKE_PREFIX_PATH=PREFIX
#   build-example/wrinkles_vulkan_example PREFIX/share/wrinkles/shaders/spirv
cmake_minimum_required(VERSION 3.25)
project(wrinkles_vulkan_example LANGUAGES CXX)
if(NOT TARGET wrinkles::core)
  find_package(wrinkles REQUIRED)
endif()
find_package(Vulkan REQUIRED)
add_executable(wrinkles_vulkan_example main.cpp)
target_compile_features(wrinkles_vulkan_example PRIVATE cxx_std_20)
target_link_libraries(wrinkles_vulkan_example PRIVATE wrinkles::core Vulkan::Vulkan)
