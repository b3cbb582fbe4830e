# The conformance suite is built into opal-cts (tools/cts); ctest runs it per backend, so a
# failure names the backend, and once across both (which adds the GL-vs-Vulkan comparisons).
add_test(NAME cts_gl COMMAND opal-cts --backend gl --out ${CMAKE_BINARY_DIR}/cts/gl)
add_test(NAME cts_vulkan COMMAND opal-cts --backend vulkan --out ${CMAKE_BINARY_DIR}/cts/vulkan)
add_test(NAME cts_all COMMAND opal-cts --backend all --out ${CMAKE_BINARY_DIR}/cts/all)
add_test(NAME cts_list COMMAND opal-cts --list)
set_tests_properties(cts_list PROPERTIES PASS_REGULAR_EXPRESSION "foundation.compute_dispatch" LABELS "conformance")
set_tests_properties(cts_gl cts_vulkan cts_all PROPERTIES LABELS "conformance;gpu" TIMEOUT 900)
