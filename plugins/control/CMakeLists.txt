skygraph_add_plugin(skygraph_control follow.cpp calibrate.cpp plugin.cpp)

if(SKYGRAPH_BUILD_TESTS)
  # The controller flown against the simulator's drone profiles (sim's drone model only).
  add_executable(control_tests follow_test.cpp follow_profiles_test.cpp calibrate_test.cpp follow.cpp calibrate.cpp
                ${PROJECT_SOURCE_DIR}/plugins/sim/drone.cpp)
  target_link_libraries(control_tests PRIVATE skygraph::sdk opencv_core GTest::gtest_main)
  gtest_discover_tests(control_tests)
endif()
