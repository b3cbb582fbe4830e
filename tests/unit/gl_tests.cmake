# GL backend tests on the headless GL host (included by tests/CMakeLists.txt): the shared RHI
# tests on GL (Gl/RhiTest, rhi_tests.cmake), the GL-only RHI checks with exact answers
# (GlRhiTest), and the state save/restore tests through the C ABI (the foundation's and the
# PrtLighting runtime's, PrtRuntimeGlState).
add_executable(opal_gl_tests
    ${CMAKE_CURRENT_LIST_DIR}/gl_rhi_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/gl_state_restore_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/prt_runtime_gl_state_test.cpp)
target_link_libraries(opal_gl_tests PRIVATE opal_rhi_test_common opal_internal opal_test_hosts GTest::gtest_main)
target_compile_options(opal_gl_tests PRIVATE ${OPAL_WARNINGS})
set(opal_gl_suites Gl/RhiTest GlRhiTest GlStateRestoreTest PrtRuntimeGlState)
# The host create_gl_host picks: an EGL GPU when there is one, else OSMesa.
opal_add_gtest_suites(opal_gl_tests LABELS unit gl gpu sanitize_gpu SUITES ${opal_gl_suites})

# The same suites forced onto each context path, so both run on every machine: EGL takes Mesa's
# software device where there is no GPU. A forced host that cannot be created fails the suite
# (create_gl_host does not fall back), and a filter that matches nothing fails too.
foreach(gl_host IN ITEMS egl osmesa)
    foreach(suite IN LISTS opal_gl_suites)
        add_test(NAME ${suite}.${gl_host} COMMAND opal_gl_tests --gtest_filter=${suite}.*)
        set_tests_properties(${suite}.${gl_host} PROPERTIES LABELS "unit;gl;gpu;sanitize_gpu" TIMEOUT 300
            ENVIRONMENT OPAL_GL_HOST=${gl_host} FAIL_REGULAR_EXPRESSION " 0 tests from 0 test suites ran")
    endforeach()
endforeach()
