add_subdirectory(shaders)
# The runtime's core (libopal): context, errors, structs, the RHI, the screen-space building
# blocks modules share (screen/), the C ABI's core and the integration test scenes.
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
    screen/passes.cpp
    capi/handles.cpp
    capi/opal_core_api.cpp
    capi/opal_backend_api.cpp
    diagnostics/test_scenes.cpp
    diagnostics/scene_geometry.cpp)

# The part of the core that libopal_bake and libopal_reference call, for each one's own copy
# (errors forwarded to libopal's per-thread last error; see the top-level CMakeLists.txt):
# OPAL_BAKE_CORE_SOURCES for the bakers, OPAL_REFERENCE_CORE_SOURCES for the CPU reference
# renderers. Modules append theirs.
set(OPAL_BAKE_CORE_SOURCES
    core/allocator.cpp
    core/context.cpp
    core/result.cpp
    core/math.cpp
    core/structs.cpp)
set(OPAL_REFERENCE_CORE_SOURCES ${OPAL_BAKE_CORE_SOURCES})

# Modules: each src/<module>/module.cmake adds its run-time sources to opal_objects, its bakers
# to opal_bake_objects, its CPU reference renderers (test oracles) to opal_reference_objects,
# and what those share with the runtime to OPAL_BAKE_CORE_SOURCES / OPAL_REFERENCE_CORE_SOURCES.
# Adding a module is one name here (docs/ARCHITECTURE.md, "Adding a module").
foreach(module prt particles water)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${module}/module.cmake)
endforeach()

foreach(list OPAL_BAKE_CORE_SOURCES OPAL_REFERENCE_CORE_SOURCES)
    list(TRANSFORM ${list} PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
    set(${list} ${${list}} PARENT_SCOPE)
endforeach()
