# flexjoint's compiled modules for `pip install` (scikit-build-core, pyproject.toml):
#   flexjoint._native_sensors  the sensor pipeline (no Pinocchio)
#   flexjoint._native_kernels  plant, controller step and whole-run loop
# They are the CMake project cpp/bindings/CMakeLists.txt, built here as an external project
# in build/<wheel tag>/modules. That folder is what makes a second `pip install -e .` of the
# same tree recompile nothing that did not change: scikit-build-core deletes this project's
# CMakeCache.txt and CMakeFiles/ (and every object file in them) whenever pip gives it a new
# temporary build environment, which is every install; it leaves other folders alone. The
# external project is reconfigured each time (the paths of the new environment), its headers
# are staged once per version (cpp/cmake/stage_headers.py) and its Ninja rebuilds only what
# changed. The C++ core alone, with its unit tests: cpp/CMakeLists.txt.
#
# Optional, as the kernels always were: with no C++ compiler, no Python headers, no pybind11
# or no Pinocchio headers this installs without them, the install still succeeds and
# flexjoint runs on its Python backend (flexjoint.native.available() says why).
#
# In-place developer build (writes flexjoint/_native_*.so into the source tree):
#   python cpp/build_inplace.py
cmake_minimum_required(VERSION 3.18)
project(flexjoint LANGUAGES NONE)

include(CheckLanguage)
check_language(CXX)
if(NOT CMAKE_CXX_COMPILER)
  message(WARNING "flexjoint: no C++ compiler found; installing without the native kernels "
                  "(flexjoint runs on its Python backend)")
  return()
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
set(_fj_modules_dir "${CMAKE_BINARY_DIR}/modules")
include(ExternalProject)
ExternalProject_Add(flexjoint_modules
  SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/cpp/bindings"
  PREFIX "${_fj_modules_dir}/external"
  BINARY_DIR "${_fj_modules_dir}/build"
  CMAKE_ARGS
    -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DPython_EXECUTABLE=${Python_EXECUTABLE}
    # a path of pip's new build environment each time: the external project reconfigures,
    # finds Pinocchio's headers (cpp/cmake/FlexjointCore.cmake) and restages them only if
    # their version changed
    -DFLEXJOINT_PYBIND11_INCLUDE=${FLEXJOINT_PYBIND11_INCLUDE}
    -DFLEXJOINT_OUTPUT_DIR=${_fj_modules_dir}/out
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  USES_TERMINAL_CONFIGURE ON
  USES_TERMINAL_BUILD ON)
install(DIRECTORY "${_fj_modules_dir}/out/" DESTINATION flexjoint
        FILES_MATCHING PATTERN "_native_*.so")
