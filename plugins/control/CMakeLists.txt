skygraph_add_plugin(skygraph_control follow.cpp)

if(SKYGRAPH_BUILD_TESTS)
  add_executable(control_tests follow_test.cpp follow.cpp)
  target_link_libraries(control_tests PRIVATE skygraph::sdk GTest::gtest_main)
  gtest_discover_tests(control_tests)
endif()
