# flexjoint's Python modules, a CMake project of their own (pybind11 only; the C++ they bind
# is the core of ../include and ../src, cmake/FlexjointCore.cmake):
#   _native_sensors  the sensor pipeline (sensors.cpp; no Pinocchio)
#   _native_kernels  plant, controller step and whole-run loop: one module of several
#                    translation units that compile side by side (bind_*.cpp) over the
#                    Pinocchio instances of flexjoint_core
#
# `pip install` builds it through the top-level CMakeLists.txt, as an external project in a
# folder that scikit-build-core never clears (see there); `python cpp/build_inplace.py`
# configures it directly. Settings:
#   Python_EXECUTABLE           the Python the modules are for (its headers)
#   FLEXJOINT_OUTPUT_DIR        where the modules are written (default: this build folder)
#   FLEXJOINT_PYBIND11_INCLUDE  pybind11's headers (default: `import pybind11` of that Python)
#   FLEXJOINT_CMEEL_INCLUDE     Pinocchio's, Eigen's and Boost's (default: cmake/find_cmeel.py)
# Without Pinocchio's headers only _native_sensors is built (flexjoint then runs its plant and
# controllers on the Python backend, and flexjoint.native.unavailable_reason() says so).
cmake_minimum_required(VERSION 3.18)
project(flexjoint_modules LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
if(NOT FLEXJOINT_PYBIND11_INCLUDE)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c "import pybind11; print(pybind11.get_include())"
    OUTPUT_VARIABLE FLEXJOINT_PYBIND11_INCLUDE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(NOT FLEXJOINT_PYBIND11_INCLUDE)
  message(FATAL_ERROR "flexjoint: pybind11 not found for ${Python_EXECUTABLE} "
                      "(pip install pybind11, or set FLEXJOINT_PYBIND11_INCLUDE)")
endif()
set(FLEXJOINT_OUTPUT_DIR "${CMAKE_BINARY_DIR}" CACHE PATH "Where the modules are written")

# finds and stages the headers (pybind11's too, so that no path of pip's temporary build
# environment reaches a compiler command line); defines flexjoint_flags and flexjoint_core
include(../cmake/FlexjointCore.cmake)

set(_fj_modules _native_sensors)
Python_add_library(_native_sensors MODULE WITH_SOABI sensors.cpp)
target_include_directories(_native_sensors SYSTEM PRIVATE "${FLEXJOINT_STAGED_INCLUDE}")
target_include_directories(_native_sensors PRIVATE
  "${FLEXJOINT_CPP_DIR}/include/flexjoint" "${CMAKE_CURRENT_SOURCE_DIR}")
# no fused multiply-add (flexjoint_flags): the bits of flexjoint/sensors/pipeline.py
target_compile_options(_native_sensors PRIVATE -O2)
target_link_libraries(_native_sensors PRIVATE flexjoint_flags)

if(TARGET flexjoint_core)
  list(APPEND _fj_modules _native_kernels)
  # one module, translation units that compile side by side; the Pinocchio instances they
  # share are compiled once, in flexjoint_core (../src/pinocchio_instances.cpp)
  Python_add_library(_native_kernels MODULE WITH_SOABI
    kernels.cpp bind_plant.cpp bind_control.cpp bind_run.cpp)
  target_include_directories(_native_kernels PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  # ... compiled as one unity unit beside the instances: each binding unit instantiates
  # again most of what the others do (through the inline bodies of system.hpp,
  # native_plant.hpp and control.hpp; bind_run.cpp alone includes them all), so on 2 cores
  # four units cost 420 CPU-s and 224 s of wall time where one costs less than two of them
  # (benchmarks/README.md, "The compiled kernels"). -DFLEXJOINT_UNITY=OFF compiles them apart.
  option(FLEXJOINT_UNITY "Compile the binding units of _native_kernels as one" ON)
  if(FLEXJOINT_UNITY)
    set_target_properties(_native_kernels PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
  target_link_libraries(_native_kernels PRIVATE flexjoint_core)
endif()

foreach(_fj_module IN LISTS _fj_modules)
  set_target_properties(${_fj_module} PROPERTIES
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY "${FLEXJOINT_OUTPUT_DIR}")
  target_link_options(${_fj_module} PRIVATE -s)
endforeach()
