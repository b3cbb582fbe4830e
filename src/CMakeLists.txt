add_subdirectory(shaders)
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
    prt/bake/bake.cpp
    capi/opal_prt_bake_api.cpp
    prt/probes/probes.cpp
    capi/opal_prt_probe_api.cpp
    prt/cpca/cpca.cpp
    capi/opal_prt_cpca_api.cpp
    prt/relight/relight.cpp
    capi/opal_prt_relight_api.cpp
    prt/runtime/runtime.cpp
    capi/opal_prt_runtime_api.cpp
    capi/prt_mesh_checks.cpp
    prt/glossy/glossy.cpp
    capi/opal_prt_glossy_api.cpp
    prt/asset/asset.cpp
    prt/asset/format.cpp
    capi/opal_prt_asset_api.cpp)

# ParticleFX: each part of src/particles/ lists its sources in its own fragment.
file(GLOB particle_source_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/particles/*.cmake)
foreach(list IN LISTS particle_source_lists)
    include(${list})
endforeach()
