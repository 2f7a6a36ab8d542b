# MAVLink v2 (the wire format, our messages) and RTP/H.264 video, shared by mavlink.link and sim.mavlink.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBAV_ENC REQUIRED IMPORTED_TARGET libavcodec libavutil)

add_library(skygraph_mavlink_protocol STATIC mavlink.cpp rtp.cpp)
set_target_properties(skygraph_mavlink_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(skygraph_mavlink_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The H.264 decoder and the socket helpers are the AR.Drone link's.
target_link_libraries(skygraph_mavlink_protocol PUBLIC opencv_core opencv_imgproc PkgConfig::LIBAV_ENC skygraph_ardrone_protocol)

skygraph_add_plugin(skygraph_mavlink link.cpp LIBRARIES skygraph_mavlink_protocol)

skygraph_add_fuzzer(mavlink mavlink_fuzz.cpp LIBRARIES skygraph_mavlink_protocol
                    SEEDS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds/mavlink)

if(SKYGRAPH_BUILD_TESTS)
  add_executable(mavlink_tests protocol_test.cpp link_test.cpp link.cpp)
  target_link_libraries(mavlink_tests PRIVATE skygraph::sdk skygraph_mavlink_protocol GTest::gtest_main)
  gtest_discover_tests(mavlink_tests PROPERTIES TIMEOUT 120)
endif()
