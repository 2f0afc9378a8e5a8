# The bar vibration from C++ with a behaviour named on the command line,
# built against an installed nspfem (cmake/install.sh PREFIX):
#
#   cmake -S examples/cpp -B build -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build build
#   build/bar elastic                              # built-in behaviour
#   build/bar /path/libBehaviour.so Elasticity     # MFront behaviour
cmake_minimum_required(VERSION 3.16)
project(nspfem_bar LANGUAGES CXX)

find_package(nspfem 0.1 REQUIRED)

add_executable(bar bar.cpp)
target_compile_features(bar PRIVATE cxx_std_17)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(bar PRIVATE -Wall -Wextra -Werror)
endif()
target_link_libraries(bar PRIVATE nspfem::nspfem)
