# The RHI tests every backend shares (rhi_test.cpp) and their fixture (included by
# tests/CMakeLists.txt). An object library, so that each backend's test binary links the
# TEST_P bodies and instantiates them for its own backend: gl_tests.cmake (Gl/RhiTest) and
# vulkan_rhi_test.cmake (Vulkan/RhiTest).
add_library(opal_rhi_test_common OBJECT
    ${CMAKE_CURRENT_LIST_DIR}/rhi_test_fixture.cpp
    ${CMAKE_CURRENT_LIST_DIR}/rhi_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/screen_passes_test.cpp)
# The hosts call the C ABI, which opal_internal provides, so they link first.
target_link_libraries(opal_rhi_test_common PUBLIC opal_test_hosts opal_tool_support opal_internal GTest::gtest)
target_include_directories(opal_rhi_test_common PUBLIC ${CMAKE_CURRENT_LIST_DIR})
target_compile_options(opal_rhi_test_common PRIVATE ${OPAL_WARNINGS})
