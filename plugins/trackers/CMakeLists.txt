set(trackers_sources template_match.cpp camshift.cpp opencv_trackers.cpp)
set(trackers_libs skygraph_colour opencv_imgproc opencv_video opencv_tracking)
skygraph_add_plugin(skygraph_trackers ${trackers_sources} plugin.cpp LIBRARIES ${trackers_libs})

if(SKYGRAPH_BUILD_TESTS)
  add_executable(trackers_tests trackers_test.cpp ${trackers_sources})
  target_link_libraries(trackers_tests PRIVATE skygraph::sdk ${trackers_libs} GTest::gtest_main)
  gtest_discover_tests(trackers_tests PROPERTIES TIMEOUT 120)
endif()
