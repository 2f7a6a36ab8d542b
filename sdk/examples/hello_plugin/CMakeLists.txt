# An out-of-tree skygraph plugin: find the installed SDK, make one call.
cmake_minimum_required(VERSION 3.22)
project(hello_plugin LANGUAGES CXX)

find_package(skygraph REQUIRED)
skygraph_add_plugin(hello gamma.cpp)

# Its unit test uses the SDK's harness, like any in-tree plugin test.
find_package(GTest)
if(GTest_FOUND)
  add_executable(hello_test gamma_test.cpp)
  target_link_libraries(hello_test PRIVATE skygraph::sdk GTest::gtest_main)
endif()
