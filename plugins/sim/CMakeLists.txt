set(sim_sources scenario.cpp randomize.cpp ground.cpp people.cpp drone.cpp world.cpp nodes.cpp ardrone_server.cpp mavlink_vehicle.cpp)
skygraph_add_plugin(skygraph_sim ${sim_sources} LIBRARIES opencv_imgproc opencv_imgcodecs skygraph_ardrone_protocol skygraph_mavlink_protocol)

skygraph_add_fuzzer(at at_fuzz.cpp ${sim_sources} LIBRARIES skygraph::sdk opencv_imgproc opencv_imgcodecs skygraph_ardrone_protocol skygraph_mavlink_protocol
                    SEEDS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds/at ${PROJECT_SOURCE_DIR}/../shared/ardrone/vectors)
skygraph_add_fuzzer(scenario scenario_fuzz.cpp ${sim_sources} LIBRARIES skygraph::sdk opencv_imgproc opencv_imgcodecs skygraph_ardrone_protocol skygraph_mavlink_protocol
                    SEEDS ${PROJECT_SOURCE_DIR}/graphs/scenarios)

if(SKYGRAPH_BUILD_TESTS)
  add_executable(sim_tests sim_test.cpp ardrone_server_test.cpp mavlink_vehicle_test.cpp ${sim_sources})
  target_link_libraries(sim_tests PRIVATE skygraph::sdk opencv_imgproc opencv_imgcodecs skygraph_ardrone_protocol skygraph_mavlink_protocol GTest::gtest_main)
  target_compile_definitions(sim_tests PRIVATE SKYGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               SKYGRAPH_TEST_OUT="${CMAKE_BINARY_DIR}/test-output")
  gtest_discover_tests(sim_tests PROPERTIES TIMEOUT 120)

  add_executable(sim_bench sim_bench.cpp ${sim_sources})
  target_link_libraries(sim_bench PRIVATE skygraph::sdk opencv_imgproc opencv_imgcodecs skygraph_ardrone_protocol skygraph_mavlink_protocol benchmark::benchmark)
  target_compile_definitions(sim_bench PRIVATE SKYGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

  # Only the flight model: the world, its renderer and the servers are not needed.
  add_executable(drone_reach drone_reach.cpp drone.cpp scenario.cpp randomize.cpp)
  target_link_libraries(drone_reach PRIVATE skygraph::sdk opencv_imgproc opencv_imgcodecs)
endif()
