# 64-bit Arm Linux (Debian g++-aarch64-linux-gnu); test executables run on the build machine
# through qemu-user (Debian qemu-user). CMake uses CMAKE_CROSSCOMPILING_EMULATOR for add_test()
# commands that name an executable target and for gtest_discover_tests().
#
# Use: cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=toolchain/aarch64-linux-gnu.cmake
#
# GoogleTest: Debian's libgtest-dev installs x86-64 libraries only, which this toolchain cannot
# link (and CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY keeps find_package(GTest) from finding them).
# The same package ships the sources in /usr/src/googletest, so a cross build compiles them
# itself, for example in tests/CMakeLists.txt instead of find_package(GTest REQUIRED):
#
#   if(CMAKE_CROSSCOMPILING)
#     set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
#     add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
#     # defines gtest, gtest_main, gmock, gmock_main and the aliases GTest::gtest, GTest::gtest_main
#   else()
#     find_package(GTest REQUIRED)
#   endif()
#   include(GoogleTest)
#   ...
#   gtest_discover_tests(test_x DISCOVERY_TIMEOUT 120)  # discovery runs under qemu-aarch64 too
#
# Checked with googletest 1.12.1 (Debian bookworm) and CMake 3.25: builds, discovers and passes
# under qemu-aarch64. Discovery and tests are slower under emulation; allow for it in timeouts.

set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# -L: where qemu-aarch64 finds the target's dynamic loader and libraries (libc6-arm64-cross).
set(CMAKE_CROSSCOMPILING_EMULATOR "qemu-aarch64;-L;/usr/aarch64-linux-gnu")

set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Eigen is header-only and architecture-independent: use the host's libeigen3-dev directly
# (see cmake/eigen_config.cmake), without opening the package search to other x86-64 packages.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen3Config.cmake of the host's libeigen3-dev")
