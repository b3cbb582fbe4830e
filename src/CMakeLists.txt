add_subdirectory(shaders)
# The runtime's core (libopal): context, errors, structs, the RHI, the C ABI's core and the
# integration test scenes.
target_sources(opal_objects PRIVATE
    core/allocator.cpp
    core/context.cpp
    core/result.cpp
    core/math.cpp
    core/structs.cpp
    rhi/formats.cpp
    rhi/frame_view.cpp
    rhi/shaders.cpp
    rhi/texture_pool.cpp
    rhi/host_resources.cpp
    rhi/command_rules.cpp
    capi/handles.cpp
    capi/opal_core_api.cpp
    capi/opal_backend_api.cpp
    diagnostics/test_scenes.cpp
    diagnostics/scene_geometry.cpp)

# The part of the core the bakers call, for libopal_bake's own copy (errors forwarded to
# libopal's per-thread last error; see the top-level CMakeLists.txt). Modules append theirs.
set(OPAL_BAKE_CORE_SOURCES
    core/allocator.cpp
    core/context.cpp
    core/result.cpp
    core/math.cpp
    core/structs.cpp)

# Modules: each src/<module>/module.cmake adds its run-time sources to opal_objects, its bakers
# to opal_bake_objects and what the bakers share with the runtime to OPAL_BAKE_CORE_SOURCES.
# Adding a module is one name here (docs/ARCHITECTURE.md, "Adding a module").
foreach(module prt particles)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${module}/module.cmake)
endforeach()

list(TRANSFORM OPAL_BAKE_CORE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set(OPAL_BAKE_CORE_SOURCES ${OPAL_BAKE_CORE_SOURCES} PARENT_SCOPE)
