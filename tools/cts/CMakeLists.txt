# opal-cts: the runner (this folder) and the test bodies (tests/conformance/).
file(GLOB conformance_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/conformance/*.cpp)
add_executable(opal-cts main.cpp report.cpp test_context.cpp ${conformance_sources})
target_include_directories(opal-cts PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The particle tests compare the renderers with libopal_reference's CPU images, so opal-cts
# needs that library (installed with the SDK) at run time.
target_link_libraries(opal-cts PRIVATE opal_tool_support opal_test_hosts opal_reference_for_internal)
target_compile_options(opal-cts PRIVATE ${OPAL_WARNINGS})
install(TARGETS opal-cts RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
