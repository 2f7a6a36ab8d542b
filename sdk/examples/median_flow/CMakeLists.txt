# An out-of-tree tracker: find the installed SDK, one call builds the plugin.
cmake_minimum_required(VERSION 3.22)
project(median_flow LANGUAGES CXX)

find_package(skygraph REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS imgproc video)
skygraph_add_plugin(median_flow median_flow.cpp LIBRARIES opencv_imgproc opencv_video)

find_package(GTest)
if(GTest_FOUND)
  add_executable(median_flow_test median_flow_test.cpp)
  target_link_libraries(median_flow_test PRIVATE skygraph::sdk opencv_imgproc opencv_video GTest::gtest_main)
endif()
