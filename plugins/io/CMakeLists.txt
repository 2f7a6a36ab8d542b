skygraph_add_plugin(skygraph_io io_nodes.cpp recording.cpp LIBRARIES opencv_videoio opencv_imgcodecs opencv_imgproc)

if(SKYGRAPH_BUILD_TESTS)
  add_executable(io_tests io_test.cpp io_nodes.cpp recording.cpp)
  target_link_libraries(io_tests PRIVATE skygraph::sdk opencv_videoio opencv_imgcodecs opencv_imgproc GTest::gtest_main)
  gtest_discover_tests(io_tests PROPERTIES TIMEOUT 60)
endif()
