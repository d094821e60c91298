# The consumers of tests/install.cmake, built against an installed kanesim
# through its CMake package: -DCMAKE_PREFIX_PATH=PREFIX. -DWITH_CXX=OFF leaves
# the C++ program out (no C++ compiler).
cmake_minimum_required(VERSION 3.18)
project(kanesim_consumers LANGUAGES C)
option(WITH_CXX "Build the C++ consumer too" ON)
find_package(kanesim REQUIRED)
add_executable(consumer_c consumer.c)
target_link_libraries(consumer_c PRIVATE kanesim::kanesim)
if(WITH_CXX)
  enable_language(CXX)
  add_executable(consumer_cxx consumer.cpp)
  target_link_libraries(consumer_cxx PRIVATE kanesim::kanesim)
endif()
