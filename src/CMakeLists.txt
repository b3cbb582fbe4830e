add_subdirectory(shaders)
# The runtime (libopal): what a shipped game links.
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
    capi/handles.cpp
    capi/opal_core_api.cpp
    capi/opal_backend_api.cpp
    diagnostics/test_scenes.cpp
    diagnostics/scene_geometry.cpp
    prt/sh/sh.cpp
    prt/sh/sh_rotation.cpp
    prt/sh/sh_product.cpp
    capi/opal_prt_api.cpp
    prt/relight/relight.cpp
    capi/opal_prt_relight_api.cpp
    prt/probes/grid.cpp
    capi/prt_probe_checks.cpp
    capi/opal_prt_probe_sample_api.cpp
    capi/opal_prt_cpca_api.cpp
    prt/glossy/lobe.cpp
    capi/opal_prt_glossy_lobe_api.cpp
    prt/runtime/runtime.cpp
    capi/opal_prt_runtime_api.cpp
    prt/asset/asset.cpp
    prt/asset/format.cpp
    capi/opal_prt_asset_api.cpp)

# The bakers (libopal_bake): diffuse, glossy and probe transfer baking on Embree, and CPCA
# compression. They use the runtime's core and SH toolkit (compiled into libopal_bake once more
# as opal_bake_core, see the top-level CMakeLists.txt).
target_sources(opal_bake_objects PRIVATE
    prt/bake/bake.cpp
    capi/prt_mesh_checks.cpp
    capi/opal_prt_bake_api.cpp
    prt/probes/probes.cpp
    capi/opal_prt_probe_api.cpp
    prt/cpca/cpca.cpp
    capi/opal_prt_cpca_compress_api.cpp
    prt/glossy/glossy.cpp
    capi/opal_prt_glossy_api.cpp)
# The part of the runtime the bakers call, for libopal_bake's own copy (errors forwarded to
# libopal's per-thread last error).
set(OPAL_BAKE_CORE_SOURCES
    core/allocator.cpp
    core/context.cpp
    core/result.cpp
    core/math.cpp
    core/structs.cpp
    prt/sh/sh.cpp
    prt/sh/sh_rotation.cpp
    prt/sh/sh_product.cpp
    prt/glossy/lobe.cpp
    capi/prt_probe_checks.cpp)
list(TRANSFORM OPAL_BAKE_CORE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set(OPAL_BAKE_CORE_SOURCES ${OPAL_BAKE_CORE_SOURCES} PARENT_SCOPE)

# ParticleFX: each part of src/particles/ lists its sources in its own fragment.
file(GLOB particle_source_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/particles/*.cmake)
foreach(list IN LISTS particle_source_lists)
    include(${list})
endforeach()
