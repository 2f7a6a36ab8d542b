# The engine, read in the order data moves: loader → registry → executor; cli on top.
add_library(skygraph_engine STATIC
  loader/graph_file.cpp loader/build.cpp
  registry/registry.cpp
  executor/session.cpp executor/sync.cpp executor/realtime.cpp
  cli/commands.cpp cli/compare.cpp cli/sweep.cpp cli/slurm.cpp)
target_include_directories(skygraph_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(skygraph_engine PUBLIC skygraph::sdk Boost::filesystem Threads::Threads)

add_executable(skygraph cli/main.cpp)
target_link_libraries(skygraph PRIVATE skygraph_engine CLI11::CLI11)
set_target_properties(skygraph PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS skygraph RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Seeds: every graph in the tree (graphs/variants/ exercises extends:) and --set examples.
skygraph_add_fuzzer(graph loader/graph_file_fuzz.cpp LIBRARIES skygraph_engine
                    SEEDS ${PROJECT_SOURCE_DIR}/graphs ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds/graph
                    DEPENDS skygraph_util skygraph_sim skygraph_io skygraph_vision skygraph_trackers skygraph_predict
                            skygraph_eval skygraph_control skygraph_ardrone)

if(SKYGRAPH_BUILD_TESTS)
  add_executable(framework_tests
    loader/graph_file_test.cpp loader/build_test.cpp registry/registry_test.cpp
    executor/sync_test.cpp executor/realtime_test.cpp cli/sweep_test.cpp)
  target_link_libraries(framework_tests PRIVATE skygraph_engine skygraph_test_nodes GTest::gtest_main)
  target_compile_definitions(framework_tests PRIVATE
    SKYGRAPH_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/plugins"
    SKYGRAPH_BUILD_PLUGIN_DIR="${SKYGRAPH_PLUGIN_DIR}")
  add_dependencies(framework_tests skygraph_util test_faulty test_wrong_abi test_no_entry test_duplicate)
  gtest_discover_tests(framework_tests PROPERTIES TIMEOUT 60)
endif()
