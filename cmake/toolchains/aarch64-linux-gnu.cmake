# Cross-compiling for 64-bit ARM Linux with Debian's crossbuild-essential-arm64 and multiarch
# libraries (libmeshoptimizer-dev:arm64, libgtest-dev:arm64); tests run under qemu-user.
#   cmake -S . -B build/aarch64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake -DWRINKLES_BUILD_IO=OFF
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
# ctest and gtest_discover_tests run the programs through the emulator. The loader and libc are the
# multiarch ones (libc6:arm64, which the :arm64 -dev packages pull in, under /lib): the cross
# toolchain's own loader in /usr/aarch64-linux-gnu would load that other libc build beside it, and a
# program then hangs at its first thread.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /)
