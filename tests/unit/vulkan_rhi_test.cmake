# Vulkan backend tests on the headless Vulkan host (lavapipe without a GPU), with the validation
# layer (included by tests/CMakeLists.txt): the shared RHI tests on Vulkan (Vulkan/RhiTest,
# rhi_tests.cmake), the Vulkan-only RHI checks (VulkanRhiTest) and the barrier derivation rules
# without a device (VulkanSync).
add_executable(vulkan_rhi_test ${CMAKE_CURRENT_SOURCE_DIR}/unit/vulkan_rhi_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/unit/vulkan_sync_test.cpp)
# The hosts call the C ABI, which opal_internal provides, so they link first.
target_link_libraries(vulkan_rhi_test PRIVATE opal_rhi_test_common opal_test_hosts opal_internal GTest::gtest_main)
target_compile_options(vulkan_rhi_test PRIVATE ${OPAL_WARNINGS})
opal_add_gtest_suites(vulkan_rhi_test LABELS unit vulkan gpu sanitize_gpu SUITES Vulkan/RhiTest VulkanRhiTest VulkanSync)
