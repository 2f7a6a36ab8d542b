# Engine-level test helpers, test plugins, end-to-end tests and benchmarks.
add_library(skygraph_test_nodes INTERFACE)
target_include_directories(skygraph_test_nodes INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(skygraph_test_nodes INTERFACE skygraph::sdk)

set(test_plugin_dir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
skygraph_add_plugin(test_faulty plugins/faulty_plugin.cpp LIBRARIES skygraph_test_nodes OUTPUT_DIRECTORY ${test_plugin_dir})
skygraph_add_plugin(test_duplicate plugins/duplicate_plugin.cpp OUTPUT_DIRECTORY ${test_plugin_dir})
skygraph_add_plugin(test_wrong_abi plugins/wrong_abi_plugin.cpp LIBRARIES skygraph_test_nodes OUTPUT_DIRECTORY ${test_plugin_dir})
target_compile_definitions(test_wrong_abi PRIVATE SKYGRAPH_ABI_VERSION=999)
add_library(test_no_entry MODULE plugins/no_entry_plugin.cpp)
set_target_properties(test_no_entry PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${test_plugin_dir})
