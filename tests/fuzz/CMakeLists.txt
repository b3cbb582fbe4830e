# The .opalprt loader's fuzzing (opal_prt.h, HOSTILE INPUT).
#
#   opalprt_fuzz_replay  (any compiler, always built) feeds every file under corpus/ and
#                        crashes/ to the fuzz target's LLVMFuzzerTestOneInput; ctest runs it.
#   opalprt_make_corpus  writes the seed corpus (see make_corpus.cpp).
#   opalprt_fuzzer       target building the libFuzzer binary opalprt_fuzz with clang++ -fsanitize=fuzzer,address when
#                        clang++ is found (not part of `all`):
#     cmake --build build/release --target opalprt_fuzzer
#     mkdir -p /tmp/opalprt-corpus
#     build/release/tests/fuzz/opalprt_fuzz -max_total_time=600 -rss_limit_mb=2048 \
#         -artifact_prefix=tests/fuzz/crashes/ /tmp/opalprt-corpus tests/fuzz/corpus
#   Commit every crash input under crashes/ (with the fix), so the replay keeps checking it, and
#   the run's minimised corpus under corpus/found/:
#     build/release/tests/fuzz/opalprt_fuzz -merge=1 tests/fuzz/corpus/found /tmp/opalprt-corpus
#   corpus/ holds the seeds written by opalprt_make_corpus; corpus/found/ the merged corpus of
#   a 6-minute run (893530 executions, no crash).
set(OPAL_FUZZ_CODEC ${PROJECT_SOURCE_DIR}/src/prt/asset/asset.cpp ${PROJECT_SOURCE_DIR}/src/prt/asset/format.cpp)

add_executable(opalprt_fuzz_replay opalprt_fuzz.cpp replay_main.cpp ${OPAL_FUZZ_CODEC})
target_include_directories(opalprt_fuzz_replay PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(opalprt_fuzz_replay PRIVATE draco::draco)
target_compile_options(opalprt_fuzz_replay PRIVATE ${OPAL_WARNINGS})
add_test(NAME opalprt_fuzz_replay
         COMMAND opalprt_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus ${CMAKE_CURRENT_SOURCE_DIR}/crashes)
set_tests_properties(opalprt_fuzz_replay PROPERTIES LABELS "unit;sanitize;fuzz" TIMEOUT 300)

add_executable(opalprt_make_corpus make_corpus.cpp ${OPAL_FUZZ_CODEC})
target_include_directories(opalprt_make_corpus PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(opalprt_make_corpus PRIVATE draco::draco)
target_compile_options(opalprt_make_corpus PRIVATE ${OPAL_WARNINGS})

find_program(OPAL_CLANGXX NAMES clang++ clang++-14)
if(OPAL_CLANGXX)
    get_target_property(draco_location draco::draco IMPORTED_LOCATION_NONE)
    if(NOT draco_location)
        get_target_property(draco_location draco::draco LOCATION)
    endif()
    set(fuzzer ${CMAKE_CURRENT_BINARY_DIR}/opalprt_fuzz)
    add_custom_command(OUTPUT ${fuzzer}
        COMMAND ${OPAL_CLANGXX} -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined
                -fno-sanitize-recover=undefined -I${PROJECT_SOURCE_DIR}/include -I${PROJECT_SOURCE_DIR}/src
                ${CMAKE_CURRENT_SOURCE_DIR}/opalprt_fuzz.cpp ${OPAL_FUZZ_CODEC} ${draco_location} -o ${fuzzer}
        DEPENDS opalprt_fuzz.cpp opalprt_checksums.h ${OPAL_FUZZ_CODEC} ${PROJECT_SOURCE_DIR}/src/prt/asset/asset.h
                ${PROJECT_SOURCE_DIR}/include/opal/opal_prt.h
        COMMENT "Building the libFuzzer target opalprt_fuzzer with ${OPAL_CLANGXX}"
        VERBATIM)
    add_custom_target(opalprt_fuzzer DEPENDS ${fuzzer})
else()
    message(STATUS "clang++ not found: the libFuzzer target opalprt_fuzzer is not available "
                   "(opalprt_fuzz_replay still replays the corpus)")
endif()
