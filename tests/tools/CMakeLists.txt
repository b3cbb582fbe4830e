# Tests of the tools: the mesh and OpenEXR loaders (fixtures built in the tests), the real data
# when fetched, and the opal-bake command line.
find_package(draco REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_executable(opal_tool_tests mesh_io_test.cpp exr_io_test.cpp real_data_test.cpp)
target_link_libraries(opal_tool_tests PRIVATE opal_tool_io draco::draco nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(opal_tool_tests PRIVATE OPAL_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/build/data")
target_compile_options(opal_tool_tests PRIVATE ${OPAL_WARNINGS})
opal_add_gtest_suites(opal_tool_tests LABELS unit tools sanitize SUITES ToolMeshObj ToolMeshGltf ToolMeshFiles ToolExr)
opal_add_gtest_suites(opal_tool_tests LABELS tools data SUITES ToolRealData)

# The opal-bake command line: usage errors, and byte-identical output for 1 and 2 threads.
foreach(check usage determinism)
    add_test(NAME opal_bake_${check}
             COMMAND ${CMAKE_COMMAND} -DBAKE=$<TARGET_FILE:opal-bake> -DFIXTURE=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/box_on_plane.obj
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/opal_bake_${check} -DCHECK=${check}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/opal_bake_cli.cmake)
    set_tests_properties(opal_bake_${check} PROPERTIES LABELS "tools" TIMEOUT 300)
endforeach()
