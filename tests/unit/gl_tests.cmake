# GL backend tests on the headless OSMesa host (included by tests/CMakeLists.txt): RHI-level
# checks with exact answers, and the state save/restore test through the C ABI.
add_executable(opal_gl_tests
    ${CMAKE_CURRENT_LIST_DIR}/gl_rhi_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/gl_state_restore_test.cpp)
target_link_libraries(opal_gl_tests PRIVATE opal_internal opal_test_hosts GTest::gtest_main)
target_compile_options(opal_gl_tests PRIVATE ${OPAL_WARNINGS})
opal_add_gtest_suites(opal_gl_tests LABELS unit gl gpu sanitize_gpu SUITES GlRhiTest GlStateRestoreTest)
