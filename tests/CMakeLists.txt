find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests of the core and the RHI on the null backend, and the C API argument tests.
add_executable(opal_unit_tests
    unit/math_test.cpp
    unit/structs_test.cpp
    unit/frame_view_test.cpp
    capi/context_api_test.cpp
    capi/bad_input_test.cpp)
target_link_libraries(opal_unit_tests PRIVATE opal_internal GTest::gtest_main)
target_compile_options(opal_unit_tests PRIVATE ${OPAL_WARNINGS})
gtest_discover_tests(opal_unit_tests PROPERTIES LABELS "unit;capi;sanitize" DISCOVERY_TIMEOUT 60)

# C API argument tests on the real backends (headless hosts).
add_executable(opal_backend_capi_tests capi/backend_bad_input_test.cpp)
target_link_libraries(opal_backend_capi_tests PRIVATE opal_internal opal_test_hosts GTest::gtest_main)
target_compile_options(opal_backend_capi_tests PRIVATE ${OPAL_WARNINGS})
gtest_discover_tests(opal_backend_capi_tests PROPERTIES LABELS "capi;gpu" DISCOVERY_TIMEOUT 60)

# Backend-specific RHI and integration tests contributed per backend.
file(GLOB backend_test_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cmake)
foreach(list IN LISTS backend_test_lists)
    include(${list})
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/abi/CMakeLists.txt)
    add_subdirectory(abi)
endif()
add_subdirectory(conformance)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
    add_subdirectory(bench)
endif()
