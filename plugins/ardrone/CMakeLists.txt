# The AR.Drone 2.0 protocol (AT, navdata, PaVE, H.264), shared by ardrone.link and sim.ardrone.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavcodec libavutil)

add_library(skygraph_ardrone_protocol STATIC at.cpp navdata.cpp pave.cpp h264.cpp net.cpp)
set_target_properties(skygraph_ardrone_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(skygraph_ardrone_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(skygraph_ardrone_protocol PUBLIC opencv_core opencv_imgproc PkgConfig::LIBAV)

skygraph_add_plugin(skygraph_ardrone link.cpp LIBRARIES skygraph_ardrone_protocol)

# Seeds: the protocol's vectors and node-ar-drone's real captures (when the set-up step installed it).
skygraph_add_fuzzer(navdata navdata_fuzz.cpp LIBRARIES skygraph_ardrone_protocol
                    SEEDS ${PROJECT_SOURCE_DIR}/../shared/ardrone/vectors /var/cache/skygraph/npm/node_modules/ar-drone/test/fixtures)
skygraph_add_fuzzer(pave pave_fuzz.cpp LIBRARIES skygraph_ardrone_protocol
                    SEEDS ${PROJECT_SOURCE_DIR}/../shared/ardrone/vectors /var/cache/skygraph/npm/node_modules/ar-drone/test/fixtures)

if(SKYGRAPH_BUILD_TESTS)
  add_executable(ardrone_tests protocol_test.cpp)
  target_link_libraries(ardrone_tests PRIVATE skygraph_ardrone_protocol GTest::gtest_main)
  target_compile_definitions(ardrone_tests PRIVATE SKYGRAPH_VECTORS_DIR="${PROJECT_SOURCE_DIR}/../shared/ardrone/vectors")
  gtest_discover_tests(ardrone_tests PROPERTIES TIMEOUT 60)

  add_executable(link_tests link_test.cpp link.cpp)
  target_link_libraries(link_tests PRIVATE skygraph::sdk skygraph_ardrone_protocol GTest::gtest_main)
  gtest_discover_tests(link_tests PROPERTIES TIMEOUT 60)
endif()
