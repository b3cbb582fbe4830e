# opal-bake links the shared libopal: it uses the public C API only.
add_executable(opal-bake main.cpp)
target_link_libraries(opal-bake PRIVATE opal opal_bake opal_tool_io)
target_compile_options(opal-bake PRIVATE ${OPAL_WARNINGS})
install(TARGETS opal-bake RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
