# flexjoint's compiled modules, built by scikit-build-core (pyproject.toml) or by hand:
#   flexjoint._native_sensors  the sensor pipeline (cpp/bindings/sensors.cpp; no Pinocchio)
#   flexjoint._native_kernels  plant, controller step and whole-run loop: one module of several
#                              translation units that compile side by side (cpp/bindings/
#                              bind_*.cpp) over the Pinocchio instances of flexjoint_core
# The C++ core itself (headers, instances, unit tests) is cpp/CMakeLists.txt.
#
# Optional, as the kernels always were: with no C++ compiler, no Python headers, no pybind11
# or no Pinocchio headers this configures to nothing, the install still succeeds and flexjoint
# runs on its Python backend (flexjoint.native.available() says why).
#
# In-place developer build (writes flexjoint/_native_*.so into the source tree):
#   cmake -S . -B build/inplace -G Ninja -DFLEXJOINT_INPLACE=ON -DPython_EXECUTABLE=$(which python)
#   cmake --build build/inplace        (or: python cpp/build_inplace.py)
cmake_minimum_required(VERSION 3.18)
project(flexjoint LANGUAGES NONE)

option(FLEXJOINT_INPLACE "Write the modules into the source tree's flexjoint/ folder" OFF)

include(CheckLanguage)
check_language(CXX)
if(NOT CMAKE_CXX_COMPILER)
  message(WARNING "flexjoint: no C++ compiler found; installing without the native kernels "
                  "(flexjoint runs on its Python backend)")
  return()
endif()
enable_language(CXX)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.11 COMPONENTS Interpreter Development.Module)
if(NOT Python_Development.Module_FOUND)
  message(WARNING "flexjoint: no Python headers found; installing without the native kernels")
  return()
endif()
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c "import pybind11; print(pybind11.get_include())"
  OUTPUT_VARIABLE FLEXJOINT_PYBIND11_INCLUDE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT FLEXJOINT_PYBIND11_INCLUDE)
  message(WARNING "flexjoint: pybind11 not found; installing without the native kernels")
  return()
endif()

# finds and stages the headers (pybind11's too: the modules are plain Python_add_library
# targets so that no path of the temporary build environment reaches a command line)
include(cpp/cmake/FlexjointCore.cmake)

set(_fj_modules _native_sensors)
Python_add_library(_native_sensors MODULE WITH_SOABI cpp/bindings/sensors.cpp)
target_include_directories(_native_sensors SYSTEM PRIVATE "${FLEXJOINT_STAGED_INCLUDE}")
target_include_directories(_native_sensors PRIVATE cpp/include/flexjoint cpp/bindings)
# no fused multiply-add (flexjoint_flags): the bits of flexjoint/sensors/pipeline.py
target_compile_options(_native_sensors PRIVATE -O2)
target_link_libraries(_native_sensors PRIVATE flexjoint_flags)

if(TARGET flexjoint_core)
  list(APPEND _fj_modules _native_kernels)
  # one module, translation units that compile side by side; the Pinocchio instances they
  # share are compiled once, in flexjoint_core (cpp/src/pinocchio_instances.cpp)
  Python_add_library(_native_kernels MODULE WITH_SOABI
    cpp/bindings/kernels.cpp
    cpp/bindings/bind_plant.cpp
    cpp/bindings/bind_control.cpp
    cpp/bindings/bind_run.cpp)
  target_include_directories(_native_kernels PRIVATE cpp/bindings)
  target_link_libraries(_native_kernels PRIVATE flexjoint_core)
endif()

foreach(_fj_module IN LISTS _fj_modules)
  set_target_properties(${_fj_module} PROPERTIES
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_link_options(${_fj_module} PRIVATE -s)
  if(FLEXJOINT_INPLACE)
    set_target_properties(${_fj_module} PROPERTIES
      LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/flexjoint")
  endif()
endforeach()
install(TARGETS ${_fj_modules} LIBRARY DESTINATION flexjoint)
