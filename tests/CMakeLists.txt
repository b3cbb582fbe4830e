find_package(GTest REQUIRED)

# Registers one ctest entry per GoogleTest suite of `target`, with every label given.
# (gtest_discover_tests keeps only the first of several labels.)
function(opal_add_gtest_suites target)
    cmake_parse_arguments(ARG "" "TIMEOUT" "LABELS;SUITES" ${ARGN})
    if(NOT ARG_TIMEOUT)
        set(ARG_TIMEOUT 300)
    endif()
    foreach(suite IN LISTS ARG_SUITES)
        add_test(NAME ${suite} COMMAND ${target} --gtest_filter=${suite}.*:${suite}/*)
        # A suite renamed away from its filter would otherwise pass by running nothing; a suite
        # with a test that called GTEST_SKIP shows as skipped, not passed (suites whose tests
        # depend on fetched data are kept apart, so a skip never hides the others).
        set_tests_properties(${suite} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
            FAIL_REGULAR_EXPRESSION "\\[==========\\] 0 tests from"
            SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
    endforeach()
endfunction()

# Unit tests of the core and the RHI on the null backend, and the C API argument tests.
add_executable(opal_unit_tests
    unit/math_test.cpp
    unit/structs_test.cpp
    unit/frame_view_test.cpp
    unit/host_resources_test.cpp
    unit/null_rhi_test.cpp
    capi/context_api_test.cpp
    capi/bad_input_test.cpp)
target_link_libraries(opal_unit_tests PRIVATE opal_internal opal_tool_support GTest::gtest_main)
target_compile_options(opal_unit_tests PRIVATE ${OPAL_WARNINGS})
opal_add_gtest_suites(opal_unit_tests LABELS unit capi sanitize SUITES Math Structs FrameView HostResources NullRhi ContextApi BadInput)

# C API argument tests on the real backends (headless hosts).
add_executable(opal_backend_capi_tests capi/backend_bad_input_test.cpp capi/vulkan_recording_only_test.cpp)
target_link_libraries(opal_backend_capi_tests PRIVATE opal_internal opal_test_hosts GTest::gtest_main)
target_compile_options(opal_backend_capi_tests PRIVATE ${OPAL_WARNINGS})
opal_add_gtest_suites(opal_backend_capi_tests LABELS capi gpu sanitize_gpu SUITES Backends/BackendBadInput VulkanRecordingOnly)

# Tests contributed per module and per backend (tests/unit/<name>.cmake): each adds its sources
# to the binaries above or builds its own, and registers its suites.
file(GLOB backend_test_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cmake)
foreach(list IN LISTS backend_test_lists)
    include(${list})
endforeach()

add_subdirectory(abi)
add_subdirectory(conformance)
add_subdirectory(fuzz)
add_subdirectory(bench)
add_subdirectory(tools)
