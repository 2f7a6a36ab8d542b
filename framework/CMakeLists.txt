# The engine, read in the order data moves: loader → registry → executor; cli on top.
add_library(skygraph_engine STATIC
  loader/graph_file.cpp loader/build.cpp
  registry/registry.cpp
  executor/session.cpp executor/sync.cpp executor/realtime.cpp
  cli/commands.cpp cli/compare.cpp cli/sweep.cpp cli/slurm.cpp cli/report.cpp)
target_include_directories(skygraph_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(skygraph_engine PUBLIC skygraph::sdk Boost::filesystem Threads::Threads
                      PRIVATE nlohmann_json::nlohmann_json opencv_imgproc opencv_imgcodecs opencv_videoio)

# skygraph report's plotting library, inlined into every page so it opens offline: vega,
# vega-lite and vega-embed from npm (the set-up step, .ci/dev, installs them). Without them the
# pages have their tables and say the plots were not built in.
set(SKYGRAPH_NPM_DIR /var/cache/skygraph/npm/node_modules CACHE PATH "node_modules with vega, vega-lite, vega-embed")
set(_vega ${SKYGRAPH_NPM_DIR}/vega/build/vega.min.js)
set(_vega_lite ${SKYGRAPH_NPM_DIR}/vega-lite/build/vega-lite.min.js)
set(_vega_embed ${SKYGRAPH_NPM_DIR}/vega-embed/build/vega-embed.min.js)
set(_report_js ${CMAKE_CURRENT_SOURCE_DIR}/cli/report.js)
set(_report_inputs ${_report_js})
if(EXISTS ${_vega} AND EXISTS ${_vega_lite} AND EXISTS ${_vega_embed})
  set(SKYGRAPH_REPORT_PLOTS ON)
  list(APPEND _report_inputs ${_vega} ${_vega_lite} ${_vega_embed})
  target_compile_definitions(skygraph_engine PRIVATE SKYGRAPH_REPORT_PLOTS=1 SKYGRAPH_VEGA_JS="${_vega}"
                             SKYGRAPH_VEGA_LITE_JS="${_vega_lite}" SKYGRAPH_VEGA_EMBED_JS="${_vega_embed}")
else()
  set(SKYGRAPH_REPORT_PLOTS OFF)
  message(WARNING "vega/vega-lite/vega-embed not found in ${SKYGRAPH_NPM_DIR} (run .ci/dev build): skygraph report will write tables without plots")
  target_compile_definitions(skygraph_engine PRIVATE SKYGRAPH_REPORT_PLOTS=0)
endif()
target_compile_definitions(skygraph_engine PRIVATE SKYGRAPH_REPORT_JS="${_report_js}")
set_source_files_properties(cli/report.cpp PROPERTIES OBJECT_DEPENDS "${_report_inputs}")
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
    executor/sync_test.cpp executor/realtime_test.cpp cli/sweep_test.cpp cli/report_test.cpp)
  target_link_libraries(framework_tests PRIVATE skygraph_engine skygraph_test_nodes nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(framework_tests PRIVATE
    SKYGRAPH_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/plugins"
    SKYGRAPH_BUILD_PLUGIN_DIR="${SKYGRAPH_PLUGIN_DIR}")
  add_dependencies(framework_tests skygraph_util test_faulty test_wrong_abi test_no_entry test_duplicate)
  gtest_discover_tests(framework_tests PROPERTIES TIMEOUT 60)
endif()
