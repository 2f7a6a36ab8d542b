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

add_executable(cli_tests e2e/cli_test.cpp)
target_link_libraries(cli_tests PRIVATE skygraph::sdk GTest::gtest_main)
target_compile_definitions(cli_tests PRIVATE SKYGRAPH_BIN="$<TARGET_FILE:skygraph>"
  SKYGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SKYGRAPH_TEST_PLUGIN_DIR="${test_plugin_dir}")
add_dependencies(cli_tests skygraph skygraph_util skygraph_sim skygraph_io skygraph_vision skygraph_trackers skygraph_predict skygraph_eval skygraph_control skygraph_ardrone skygraph_mavlink test_faulty test_wrong_abi test_no_entry test_duplicate)
gtest_discover_tests(cli_tests PROPERTIES TIMEOUT 60 TEST_FILTER "-Chain.ArdroneGraphFlies*:Chain.MavlinkGraphFlies*:Chain.ScaleFromTheVideoAtEveryAltitude:Chain.TheHeadInTheMiddleIsWaitedForNotPassedOver:Chain.ARepeatingStreamDuringAClimbDoesNotFlicker:Chain.FollowsTheWalkerOnEveryDroneProfile:Cli.CalibrateMeasuresTheServedDrone:Chain.DroneCutMidFlight*:Chain.CtrlCLandsTheDroneAndFlushes")
# Four renders and four runs of the chain: about 10 s here, several times that under ASan.
add_test(NAME Chain.ScaleFromTheVideoAtEveryAltitude COMMAND cli_tests --gtest_filter=Chain.ScaleFromTheVideoAtEveryAltitude)
set_tests_properties(Chain.ScaleFromTheVideoAtEveryAltitude PROPERTIES TIMEOUT 400)
# Two runs of 24 frames at 1280x720, the first ones searching the whole picture: 20 s here under load.
add_test(NAME Chain.TheHeadInTheMiddleIsWaitedForNotPassedOver COMMAND cli_tests --gtest_filter=Chain.TheHeadInTheMiddleIsWaitedForNotPassedOver)
set_tests_properties(Chain.TheHeadInTheMiddleIsWaitedForNotPassedOver PROPERTIES TIMEOUT 400)
# Issue 14: a recorded climb with repeated pictures through the realtime executor; six closed-loop
# episodes (one per drone profile); `skygraph calibrate` against `sim serve` in real time (~30 s).
foreach(t Chain.ARepeatingStreamDuringAClimbDoesNotFlicker Chain.FollowsTheWalkerOnEveryDroneProfile)
  add_test(NAME ${t} COMMAND cli_tests --gtest_filter=${t})
  set_tests_properties(${t} PROPERTIES TIMEOUT 600)
endforeach()
add_test(NAME Cli.CalibrateMeasuresTheServedDrone COMMAND cli_tests --gtest_filter=Cli.CalibrateMeasuresTheServedDrone)
set_tests_properties(Cli.CalibrateMeasuresTheServedDrone PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
# Whether the standard graph keeps up with the walker depends on getting the CPU in real time:
# alone, not beside another test.
add_test(NAME Chain.ArdroneGraphFliesTheSimulatedDroneOverTheProtocol COMMAND cli_tests --gtest_filter=Chain.ArdroneGraphFlies*)
set_tests_properties(Chain.ArdroneGraphFliesTheSimulatedDroneOverTheProtocol PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
# The drone is cut after 4 s of real time: how many rows exist by then depends on the CPU too
# (under ASan beside another test: 7 of the 10 it asks for).
add_test(NAME Chain.DroneCutMidFlightFailsafesAndTheDataWrittenSoFarIsIntact COMMAND cli_tests --gtest_filter=Chain.DroneCutMidFlight*)
set_tests_properties(Chain.DroneCutMidFlightFailsafesAndTheDataWrittenSoFarIsIntact PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
# The same for Ctrl-C after 8 s of real time: under ASan beside another test the drone had climbed 0.49 m of the 0.5 asked.
add_test(NAME Chain.CtrlCLandsTheDroneAndFlushes COMMAND cli_tests --gtest_filter=Chain.CtrlCLandsTheDroneAndFlushes)
set_tests_properties(Chain.CtrlCLandsTheDroneAndFlushes PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)

add_test(NAME Chain.MavlinkGraphFliesTheSimulatedVehicle COMMAND cli_tests --gtest_filter=Chain.MavlinkGraphFlies*)
set_tests_properties(Chain.MavlinkGraphFliesTheSimulatedVehicle PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)

add_test(NAME install_and_out_of_tree_plugin
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/out_of_tree.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${SKYGRAPH_SANITIZE}")
set_tests_properties(install_and_out_of_tree_plugin PROPERTIES TIMEOUT 600)

add_test(NAME node_ardrone_peer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/node_ardrone.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
# The real AR.Drone ports (node-ar-drone cannot be told others): one at a time.
set_tests_properties(node_ardrone_peer PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
# The independent MAVLink peer (node-mavlink), both sides; rtp_camera plays the vehicle's camera.
add_executable(rtp_camera e2e/rtp_camera.cpp)
target_link_libraries(rtp_camera PRIVATE skygraph_mavlink_protocol)
add_test(NAME node_mavlink_peer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/node_mavlink.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(node_mavlink_peer PROPERTIES TIMEOUT 240)
add_dependencies(cli_tests rtp_camera)
add_executable(pave_check e2e/pave_check.cpp)
target_link_libraries(pave_check PRIVATE skygraph_ardrone_protocol)
add_dependencies(cli_tests pave_check)

add_executable(engine_bench bench/engine_bench.cpp)
target_link_libraries(engine_bench PRIVATE skygraph_engine benchmark::benchmark)
target_compile_definitions(engine_bench PRIVATE SKYGRAPH_BUILD_PLUGIN_DIR="${SKYGRAPH_PLUGIN_DIR}")
add_dependencies(engine_bench skygraph_util)
# A smoke run keeps the benchmark building and working; the figures come from a full run.
add_test(NAME engine_bench_smoke COMMAND engine_bench --benchmark_filter=SyncChain --benchmark_min_time=0.01)

add_test(NAME real_footage_vtest COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/real_footage.sh $<TARGET_FILE:skygraph> ${PROJECT_SOURCE_DIR})
# The scale is searched over every size on all 795 frames (no person from above in it): slow under ASan.
set_tests_properties(real_footage_vtest PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1500)

add_test(NAME slurm_compare COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/slurm.sh $<TARGET_FILE:skygraph> ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm_compare PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
add_test(NAME aerial_photo_ground COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/aerial_photo_ground.sh $<TARGET_FILE:skygraph> ${PROJECT_SOURCE_DIR})
set_tests_properties(aerial_photo_ground PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
# skygraph report in a real browser (Debian's Chromium, headless); screenshots kept in the build.
add_test(NAME report_browser COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/report.sh $<TARGET_FILE:skygraph> ${PROJECT_SOURCE_DIR}
                                     ${CMAKE_BINARY_DIR}/test-output/report)
set_tests_properties(report_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
add_test(NAME display_xvfb COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/display.sh $<TARGET_FILE:skygraph> ${PROJECT_SOURCE_DIR}
                                   ${CMAKE_BINARY_DIR}/test-output/display)
# RUN_SERIAL: its second part flies the standard graph on the AR.Drone ports (5554-5556).
set_tests_properties(display_xvfb PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
