# skygraph_add_fuzzer(<name> <sources>... [LIBRARIES <libs>...] [SEEDS <dirs>...] [DEPENDS <targets>...])
#
# One libFuzzer target, `<name>_fuzz`, whose sources define LLVMFuzzerTestOneInput:
#  - SKYGRAPH_FUZZ=ON (preset `fuzz`, clang + ASan + UBSan): linked with libFuzzer; test `fuzz.<name>`
#    fuzzes it for SKYGRAPH_FUZZ_SECONDS from its seeds through tests/fuzz/run.sh and fails on any
#    crash, leak, timeout or sanitizer report (the input is kept in build-fuzz/fuzz/<name>/).
#  - otherwise (the default and sanitizer suites): linked with replay_main.cpp; test
#    `fuzz_replay.<name>` runs every seed and every crash saved in tests/fuzz/regressions/<name>/ once,
#    so a bug fuzzing found stays fixed in every build.
set(SKYGRAPH_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzz.<target> smoke test fuzzes for")
set(SKYGRAPH_FUZZ_DIR ${CMAKE_CURRENT_LIST_DIR})

function(skygraph_add_fuzzer name)
  if(NOT SKYGRAPH_BUILD_TESTS AND NOT SKYGRAPH_FUZZ)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "LIBRARIES;SEEDS;DEPENDS" ${ARGN})
  set(exe ${name}_fuzz)
  set(regressions ${SKYGRAPH_FUZZ_DIR}/regressions/${name})
  if(SKYGRAPH_FUZZ)
    add_executable(${exe} ${ARG_UNPARSED_ARGUMENTS})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${exe} ${ARG_UNPARSED_ARGUMENTS} ${SKYGRAPH_FUZZ_DIR}/replay_main.cpp)
  endif()
  target_link_libraries(${exe} PRIVATE ${ARG_LIBRARIES})
  target_compile_definitions(${exe} PRIVATE SKYGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                            SKYGRAPH_BUILD_PLUGIN_DIR="${SKYGRAPH_PLUGIN_DIR}")
  if(ARG_DEPENDS)
    add_dependencies(${exe} ${ARG_DEPENDS})
  endif()
  # run.sh reads the seed folders from here, so a manual long run uses the same ones as the tests.
  string(REPLACE ";" "\n" seeds "${ARG_SEEDS};${regressions}")
  file(WRITE ${CMAKE_BINARY_DIR}/fuzz/${name}.seeds "${seeds}\n")
  if(SKYGRAPH_FUZZ)
    add_test(NAME fuzz.${name} COMMAND ${SKYGRAPH_FUZZ_DIR}/run.sh --build ${CMAKE_BINARY_DIR}
                                       --seconds ${SKYGRAPH_FUZZ_SECONDS} ${name})
    set_tests_properties(fuzz.${name} PROPERTIES TIMEOUT 600 LABELS fuzz)
  else()
    add_test(NAME fuzz_replay.${name} COMMAND ${exe} ${ARG_SEEDS} ${regressions})
    set_tests_properties(fuzz_replay.${name} PROPERTIES TIMEOUT 300 LABELS fuzz)
  endif()
endfunction()
