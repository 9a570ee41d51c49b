# flexjoint's C++ core as a library, without Python: the pure headers of include/flexjoint,
# the Pinocchio instances they share (src/) and their unit tests (tests/, CTest).
#
#   cmake -S cpp -B build/cpp && cmake --build build/cpp -j 2 && ctest --test-dir build/cpp
#
# Pinocchio, Eigen and Boost come from the `pin` wheel's cmeel.prefix (cmake/FlexjointCore.cmake
# says where it looks; -DPython_EXECUTABLE=... picks the environment).
cmake_minimum_required(VERSION 3.18)
project(flexjoint_core LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

include(cmake/FlexjointCore.cmake)
if(NOT TARGET flexjoint_core)
  message(FATAL_ERROR "flexjoint: the core needs Pinocchio's headers (see above)")
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
