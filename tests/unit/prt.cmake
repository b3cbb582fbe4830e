# PrtLighting tests (included by tests/CMakeLists.txt): the SH toolkit, bakers, CPCA, probes,
# relighting, glossy transfer and assets on the CPU with their C API's argument checks, and the
# PRT images against the CPU path tracer.
target_sources(opal_unit_tests PRIVATE
    ${CMAKE_CURRENT_LIST_DIR}/prt_sh_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/prt_bake_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/prt_probe_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/prt_cpca_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/prt_relight_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/prt_glossy_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/prt_asset_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/../capi/prt_sh_api_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/../capi/prt_runtime_bad_input_test.cpp)
opal_add_gtest_suites(opal_unit_tests LABELS unit capi sanitize SUITES
    PrtShCore PrtShApi PrtBake PrtProbe PrtCpca PrtRelight PrtRuntimeBadInput PrtGlossy PrtAsset PrtAssetAddressSpace)

# The PRT images against the CPU path tracer (CPU only; heavy on rays, so not under the sanitizers).
add_executable(opal_prt_reference_tests ${CMAKE_CURRENT_LIST_DIR}/prt_reference_test.cpp)
target_link_libraries(opal_prt_reference_tests PRIVATE opal_tool_support opal_tool_io GTest::gtest_main)
target_compile_definitions(opal_prt_reference_tests PRIVATE OPAL_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/build/data")
target_compile_options(opal_prt_reference_tests PRIVATE ${OPAL_WARNINGS})
opal_add_gtest_suites(opal_prt_reference_tests LABELS unit prt SUITES PrtReference)
opal_add_gtest_suites(opal_prt_reference_tests LABELS unit prt data SUITES PrtReferenceRealData)
