# The core's build settings, shared by cpp/CMakeLists.txt (the C++ library and its tests, no
# Python module) and the top-level CMakeLists.txt (the Python modules):
#   flexjoint_flags        the flags every unit takes (results bit-identical to the Python
#                          reference: no fused multiply-add, no -ffast-math; NDEBUG)
#   flexjoint_core         the pure headers (cpp/include/flexjoint) and the Pinocchio instances
#                          they share (src/pinocchio_instances.cpp); only if Pinocchio's
#                          headers are found
#   FLEXJOINT_STAGED_INCLUDE  where the headers were staged (see below)
#
# Pinocchio, Eigen and Boost are the headers of the `pin` wheel (its cmeel.prefix/include):
# the core is header-only against them and links none of the wheel's libraries. They are
# taken from FLEXJOINT_CMEEL_INCLUDE (cache or environment variable) when it is set (a
# folder without them: no kernels), else looked for in the cmeel.prefix of
# Python_EXECUTABLE's sys.path and site-packages (cmake/find_cmeel.py).
# They (and pybind11's, if FLEXJOINT_PYBIND11_INCLUDE is set) are staged into the build
# tree once per version (cmake/stage_headers.py), so that a reinstall from a new temporary
# build environment sees the same paths and file times and recompiles nothing.

include_guard(GLOBAL)

set(FLEXJOINT_CPP_DIR "${CMAKE_CURRENT_LIST_DIR}/..")
cmake_path(NORMAL_PATH FLEXJOINT_CPP_DIR)

add_library(flexjoint_flags INTERFACE)
target_compile_features(flexjoint_flags INTERFACE cxx_std_17)
target_compile_options(flexjoint_flags INTERFACE -g0 -ffp-contract=off)
target_compile_definitions(flexjoint_flags INTERFACE NDEBUG)

set(FLEXJOINT_CMEEL_INCLUDE "$ENV{FLEXJOINT_CMEEL_INCLUDE}"
    CACHE PATH "Include folder holding pinocchio/, eigen3/ and boost/ (default: found)")

if(NOT Python_EXECUTABLE)
  find_package(Python 3 COMPONENTS Interpreter QUIET)
endif()
set(_fj_cmeel "")
if(FLEXJOINT_CMEEL_INCLUDE)
  # given (by the top-level CMakeLists.txt, which searched already, or by hand): that or none
  if(EXISTS "${FLEXJOINT_CMEEL_INCLUDE}/pinocchio/config.hpp")
    set(_fj_cmeel "${FLEXJOINT_CMEEL_INCLUDE}")
  endif()
elseif(Python_EXECUTABLE)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_LIST_DIR}/find_cmeel.py"
    OUTPUT_VARIABLE _fj_found OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _fj_rc)
  if(_fj_rc EQUAL 0 AND _fj_found)
    string(REPLACE "\n" ";" _fj_found "${_fj_found}")
    list(GET _fj_found 0 _fj_cmeel)
  endif()
endif()
if(_fj_cmeel AND NOT IS_DIRECTORY "${_fj_cmeel}/eigen3")
  set(_fj_cmeel "")
endif()

set(FLEXJOINT_STAGED_INCLUDE "")
if(_fj_cmeel OR FLEXJOINT_PYBIND11_INCLUDE)
  find_package(Python 3 COMPONENTS Interpreter REQUIRED)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_LIST_DIR}/stage_headers.py"
            "${CMAKE_BINARY_DIR}/deps" "${_fj_cmeel}" "${FLEXJOINT_PYBIND11_INCLUDE}"
    OUTPUT_VARIABLE FLEXJOINT_STAGED_INCLUDE OUTPUT_STRIP_TRAILING_WHITESPACE
    COMMAND_ERROR_IS_FATAL ANY)
endif()

if(_fj_cmeel)
  message(STATUS "flexjoint: Pinocchio, Eigen and Boost headers of ${_fj_cmeel}, "
                 "staged in ${FLEXJOINT_STAGED_INCLUDE}")
  add_library(flexjoint_core STATIC "${FLEXJOINT_CPP_DIR}/src/pinocchio_instances.cpp")
  set_target_properties(flexjoint_core PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  target_include_directories(flexjoint_core SYSTEM PUBLIC
    "${FLEXJOINT_STAGED_INCLUDE}" "${FLEXJOINT_STAGED_INCLUDE}/eigen3")
  # "system.hpp" (as the bindings include them) and <flexjoint/system.hpp> both resolve
  target_include_directories(flexjoint_core PUBLIC
    "${FLEXJOINT_CPP_DIR}/include/flexjoint" "${FLEXJOINT_CPP_DIR}/include")
  target_compile_definitions(flexjoint_core PUBLIC
    BOOST_MPL_LIMIT_LIST_SIZE=30
    BOOST_MPL_LIMIT_VECTOR_SIZE=30
    BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
    BOOST_FUSION_INVOKE_MAX_ARITY=12)
  target_compile_options(flexjoint_core PUBLIC -O3 -w)
  target_link_libraries(flexjoint_core PUBLIC flexjoint_flags)
else()
  message(WARNING
    "flexjoint: Pinocchio/Eigen headers not found (set FLEXJOINT_CMEEL_INCLUDE to the "
    "cmeel.prefix/include of a `pin` install); building without the native kernels")
endif()
