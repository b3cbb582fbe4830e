add_executable(opal-demo main.cpp prt_gallery.cpp particle_gallery.cpp)
target_link_libraries(opal-demo PRIVATE opal_tool_support opal_tool_io opal_test_hosts)
target_compile_options(opal-demo PRIVATE ${OPAL_WARNINGS})
install(TARGETS opal-demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
