set(predict_sources kalman.cpp simple_predictors.cpp)
skygraph_add_plugin(skygraph_predict ${predict_sources} plugin.cpp LIBRARIES Eigen3::Eigen)

if(SKYGRAPH_BUILD_TESTS)
  add_executable(predict_tests kalman_test.cpp simple_predictors_test.cpp ${predict_sources})
  target_link_libraries(predict_tests PRIVATE skygraph::sdk Eigen3::Eigen GTest::gtest_main)
  gtest_discover_tests(predict_tests)
endif()
