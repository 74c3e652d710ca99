find_package(benchmark REQUIRED)
add_executable(wrinkles_bench wrinkles_bench.cpp)
target_link_libraries(wrinkles_bench PRIVATE wrinkles::core benchmark::benchmark wrinkles_warnings)

add_executable(wrinkles_gl_bench gl_bench.cpp)
target_link_libraries(wrinkles_gl_bench PRIVATE wrinkles::gl benchmark::benchmark wrinkles_warnings)
