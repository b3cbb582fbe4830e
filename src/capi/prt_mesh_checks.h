// Argument checks the PRT mesh bakers (opal_prt_bake_diffuse, opal_prt_bake_glossy) share: the
// host mesh and the sampling settings, with messages naming the desc field; and the thread-count
// rule of every PRT entry point.
#pragma once

#include "core/result.h"
#include "capi/threads.h"
#include "prt/bake/bake.h"

#include <cstdint>

namespace opal::capi {

struct BakeMeshArgs {
    const float* positions;
    const float* normals;
    const float* albedos;
    const uint32_t* indices;
    uint32_t vertex_count, triangle_count;
    uint32_t mode, rays_per_vertex, bounces;
};

// NULL positions / normals / indices, zero vertex or triangle count.
core::Result check_bake_mesh_shape(const BakeMeshArgs& a);
// mode (an opal_prt_bake_mode), rays_per_vertex > 0, bounces (0 outside INTERREFLECTED, at most
// OPAL_PRT_BAKE_MAX_BOUNCES).
core::Result check_bake_sampling(const BakeMeshArgs& a);
// Finite positions and normals, no zero normal, finite albedos in [0, 1], indices in range.
core::Result check_bake_mesh_data(const BakeMeshArgs& a);

// The checked mesh as the bakers' core takes it.
prt::bake::Mesh to_bake_mesh(const BakeMeshArgs& a);


}  // namespace opal::capi
