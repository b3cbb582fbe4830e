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
    capi/handles.cpp
    capi/opal_core_api.cpp
    capi/opal_backend_api.cpp
    diagnostics/test_scenes.cpp
    diagnostics/scene_geometry.cpp
    prt/sh/sh.cpp
    prt/sh/sh_rotation.cpp
    capi/opal_prt_api.cpp)
