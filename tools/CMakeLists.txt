# Headless hosts (test/tool code: these link OSMesa and the Vulkan loader; libopal does not).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET GLOBAL osmesa)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET GLOBAL egl)
find_library(OPAL_VULKAN_LOADER NAMES vulkan REQUIRED)

# CPU references of the diagnostic shaders' arithmetic (no Opal dependency).
add_library(opal_reference_math STATIC common/reference_math.cpp)
target_include_directories(opal_reference_math PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(opal_reference_math PRIVATE ${OPAL_WARNINGS})

file(GLOB host_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hosts/*.cpp)
add_library(opal_test_hosts STATIC ${host_sources} hosts/host.h)
set_target_properties(opal_test_hosts PROPERTIES LINKER_LANGUAGE CXX)
target_include_directories(opal_test_hosts PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/include
    ${OPAL_VULKAN_INCLUDE_DIR} ${OPAL_GL_INCLUDE_DIR})
target_link_libraries(opal_test_hosts PUBLIC PkgConfig::OSMESA PkgConfig::EGL ${OPAL_VULKAN_LOADER} ${CMAKE_DL_LIBS}
    opal_reference_math)
target_compile_options(opal_test_hosts PRIVATE ${OPAL_WARNINGS})

# Shared by opal-cts and opal-demo: image files, comparison, the CPU reference rasteriser.
add_library(opal_tool_support STATIC
    common/image.cpp
    common/reference_raster.cpp
    common/test_meshes.cpp
    common/path_tracer.cpp
    common/vertex_color_raster.cpp
    common/analytic_sky.cpp
    common/prt_reference.cpp)
target_include_directories(opal_tool_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(opal_tool_support PUBLIC opal_internal opal_reference_math embree)
target_compile_options(opal_tool_support PRIVATE ${OPAL_WARNINGS})

add_subdirectory(cts)
add_subdirectory(demo)

# Mesh (glTF/glb with KHR_draco_mesh_compression, Draco, OBJ) and OpenEXR loaders for opal-bake,
# opal-demo and the tool tests (no Opal dependency).
find_package(draco REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenEXR 3 REQUIRED)
add_library(opal_tool_io STATIC common/mesh_io.cpp common/exr_io.cpp)
target_include_directories(opal_tool_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(opal_tool_io PRIVATE draco::draco nlohmann_json::nlohmann_json OpenEXR::OpenEXR)
target_compile_options(opal_tool_io PRIVATE ${OPAL_WARNINGS})

add_subdirectory(bake)
