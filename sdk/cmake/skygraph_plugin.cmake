# skygraph_add_plugin(<name> <sources>... [LIBRARIES <libs>...] [OUTPUT_DIRECTORY <dir>])
#
# Builds lib<name>.so, a plugin library the skygraph loader finds on its plugin
# path. Out of tree, after find_package(skygraph), this is the only call needed:
#
#   find_package(skygraph REQUIRED)
#   skygraph_add_plugin(hello hello.cpp)
function(skygraph_add_plugin name)
  cmake_parse_arguments(ARG "" "OUTPUT_DIRECTORY" "LIBRARIES" ${ARGN})
  add_library(${name} MODULE ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE skygraph::sdk ${ARG_LIBRARIES})
  target_compile_features(${name} PRIVATE cxx_std_20)
  set_target_properties(${name} PROPERTIES PREFIX "lib")
  if(ARG_OUTPUT_DIRECTORY)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIRECTORY})
  elseif(SKYGRAPH_IN_TREE)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SKYGRAPH_PLUGIN_DIR}
                                             INSTALL_RPATH "$ORIGIN/..")
    install(TARGETS ${name} LIBRARY DESTINATION ${SKYGRAPH_INSTALL_PLUGIN_DIR})
  else()
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endif()
endfunction()
