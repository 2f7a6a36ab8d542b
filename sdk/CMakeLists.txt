# The SDK: headers plugin authors include, and the small runtime they link.
add_library(skygraph_sdk SHARED src/spec.cpp src/yaml_params.cpp src/harness.cpp src/output_file.cpp src/csv.cpp
                                src/tracker.cpp)
add_library(skygraph::sdk ALIAS skygraph_sdk)
set_target_properties(skygraph_sdk PROPERTIES OUTPUT_NAME skygraph_sdk EXPORT_NAME sdk
                                              VERSION ${PROJECT_VERSION} SOVERSION 1)
target_include_directories(skygraph_sdk PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(skygraph_sdk PUBLIC cxx_std_20)
target_link_libraries(skygraph_sdk PUBLIC opencv_core yaml-cpp Boost::headers ${CMAKE_DL_LIBS})

install(TARGETS skygraph_sdk EXPORT skygraphTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/skygraph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

include(CMakePackageConfigHelpers)
set(cfgdir ${CMAKE_INSTALL_LIBDIR}/cmake/skygraph)
configure_package_config_file(cmake/skygraphConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/skygraphConfig.cmake
                              INSTALL_DESTINATION ${cfgdir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/skygraphConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(EXPORT skygraphTargets NAMESPACE skygraph:: DESTINATION ${cfgdir})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/skygraphConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/skygraphConfigVersion.cmake
              cmake/skygraph_plugin.cmake DESTINATION ${cfgdir})
