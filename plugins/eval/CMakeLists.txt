skygraph_add_plugin(skygraph_eval truth_eval.cpp)

if(SKYGRAPH_BUILD_TESTS)
  add_executable(eval_tests truth_eval_test.cpp truth_eval.cpp)
  target_link_libraries(eval_tests PRIVATE skygraph::sdk GTest::gtest_main)
  gtest_discover_tests(eval_tests)
endif()
