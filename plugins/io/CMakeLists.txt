skygraph_add_plugin(skygraph_io io_nodes.cpp recording.cpp display.cpp LIBRARIES opencv_videoio opencv_imgcodecs opencv_imgproc opencv_highgui)

if(SKYGRAPH_BUILD_TESTS)
  add_executable(io_tests io_test.cpp io_nodes.cpp recording.cpp display.cpp)
  target_link_libraries(io_tests PRIVATE skygraph::sdk opencv_videoio opencv_imgcodecs opencv_imgproc opencv_highgui GTest::gtest_main)
  gtest_discover_tests(io_tests PROPERTIES TIMEOUT 60)
endif()
