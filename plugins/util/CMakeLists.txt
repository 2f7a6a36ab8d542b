skygraph_add_plugin(skygraph_util test_pattern.cpp nodes.cpp LIBRARIES opencv_imgproc)

if(SKYGRAPH_BUILD_TESTS)
  add_executable(util_tests util_test.cpp test_pattern.cpp nodes.cpp)
  target_link_libraries(util_tests PRIVATE skygraph::sdk opencv_imgproc GTest::gtest_main)
  gtest_discover_tests(util_tests)
endif()
