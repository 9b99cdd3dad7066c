# One INTERFACE target holds every EIGEN_* define, so that all translation units agree on
# Eigen's ABI (alignment, assertions). Everything that uses Eigen links wheelload::eigen.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(wheelload_eigen INTERFACE)
add_library(wheelload::eigen ALIAS wheelload_eigen)
target_link_libraries(wheelload_eigen INTERFACE Eigen3::Eigen)
# Fixed-size code must never fall back to dynamic-size temporaries; no multithreading inside Eigen.
target_compile_definitions(wheelload_eigen INTERFACE EIGEN_DONT_PARALLELIZE)
# The runtime no-malloc check is an assert, so it is only active in builds without NDEBUG;
# the tests build with it on (see tests/CMakeLists.txt).
target_compile_definitions(wheelload_eigen INTERFACE EIGEN_RUNTIME_NO_MALLOC)
