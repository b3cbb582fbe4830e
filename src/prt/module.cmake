# PrtLighting (opal_prt.h). Run time: the SH toolkit, CPU relighting, probe sampling, the CPCA
# view functions and glossy lobe factors, the GPU runtime and .opalprt assets. Bakers
# (libopal_bake): diffuse, probe and glossy transfer on Embree, CPCA compression.
target_sources(opal_objects PRIVATE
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
list(APPEND OPAL_BAKE_CORE_SOURCES
    prt/sh/sh.cpp
    prt/sh/sh_rotation.cpp
    prt/sh/sh_product.cpp
    prt/glossy/lobe.cpp
    capi/prt_probe_checks.cpp)
