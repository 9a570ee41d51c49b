# The C++ core's unit tests: one executable each, run by CTest (no Python).
add_executable(test_sensors test_sensors.cpp)
target_include_directories(test_sensors PRIVATE "${FLEXJOINT_CPP_DIR}/include/flexjoint")
target_compile_options(test_sensors PRIVATE -O2)
target_link_libraries(test_sensors PRIVATE flexjoint_flags)

foreach(_fj_test test_friction test_small_cholesky test_system test_kalman test_controller)
  add_executable(${_fj_test} ${_fj_test}.cpp)
  target_link_libraries(${_fj_test} PRIVATE flexjoint_core)
endforeach()

foreach(_fj_test test_sensors test_friction test_small_cholesky test_system test_kalman test_controller)
  add_test(NAME ${_fj_test} COMMAND ${_fj_test})
endforeach()
