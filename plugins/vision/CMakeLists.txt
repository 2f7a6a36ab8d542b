# Colour helpers shared with the trackers family.
add_library(skygraph_colour STATIC colour.cpp)
set_target_properties(skygraph_colour PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(skygraph_colour PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(skygraph_colour PUBLIC skygraph::sdk opencv_imgproc)

set(vision_sources hough_head.cpp cap_model.cpp cap_model_node.cpp snake.cpp acm_clothes.cpp meanshift.cpp
    existence.cpp particular_person.cpp pf_redetect.cpp direction.cpp working_size.cpp)
skygraph_add_plugin(skygraph_vision ${vision_sources} plugin.cpp LIBRARIES skygraph_colour opencv_imgproc opencv_video opencv_imgcodecs)

skygraph_add_fuzzer(cap_model cap_model_fuzz.cpp cap_model.cpp LIBRARIES skygraph_colour opencv_imgproc opencv_imgcodecs
                    SEEDS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds/cap_model)

if(SKYGRAPH_BUILD_TESTS)
  add_executable(vision_tests vision_test.cpp working_size_test.cpp ${vision_sources})
  target_link_libraries(vision_tests PRIVATE skygraph::sdk skygraph_colour opencv_imgproc opencv_video opencv_imgcodecs GTest::gtest_main)
  gtest_discover_tests(vision_tests PROPERTIES TIMEOUT 60)
endif()

if(SKYGRAPH_BUILD_TESTS)
  set(sim_dir ${PROJECT_SOURCE_DIR}/plugins/sim)
  add_executable(vision_bench vision_bench.cpp ${vision_sources} ${sim_dir}/scenario.cpp ${sim_dir}/randomize.cpp ${sim_dir}/ground.cpp
                 ${sim_dir}/people.cpp ${sim_dir}/drone.cpp ${sim_dir}/world.cpp)
  target_link_libraries(vision_bench PRIVATE skygraph::sdk skygraph_colour opencv_imgproc opencv_video opencv_imgcodecs benchmark::benchmark)
  target_compile_definitions(vision_bench PRIVATE SKYGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
