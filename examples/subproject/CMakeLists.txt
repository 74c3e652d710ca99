# An engine that builds wrinkles from source inside its own tree (docs/engine.md, "Embedding the source tree"):
#   cmake -S examples/subproject -B build/subproject -DWRINKLES_SOURCE_DIR=/path/to/wrinkles
# It compiles at C++23 and owns a target called `wrinkles` itself; wrinkles adds only its core to the
# default build and leaves the engine's build type and tests alone.
cmake_minimum_required(VERSION 3.25)
project(engine LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(WRINKLES_SOURCE_DIR "${CMAKE_CURRENT_LIST_DIR}/../.." CACHE PATH "The wrinkles source tree")
option(ENGINE_WITH_WRINKLES "Add wrinkles (off: the engine alone, to compare caches)" ON)
add_library(wrinkles INTERFACE)  # the engine's own target of that name
if(ENGINE_WITH_WRINKLES)
  add_subdirectory(${WRINKLES_SOURCE_DIR} wrinkles-build)
  add_executable(engine ../consumer/main.cpp)
  target_link_libraries(engine PRIVATE wrinkles::core wrinkles)
endif()
