// Geometry of the integration test scenes, shared by the GPU scenes and the conformance
// suite's CPU reference rasteriser so both draw exactly the same triangles.
#pragma once

#include "core/allocator.h"

#include <cstdint>

namespace opal::diagnostics {

struct SceneVertex {
    float position[3];
    float normal[3];
};

struct SceneMesh {
    explicit SceneMesh(core::Allocator& allocator) : vertices(&allocator), indices(&allocator) {}
    core::Vector<SceneVertex> vertices;
    core::Vector<uint32_t> indices;  // triangle list
};

// A box [-1,1] x [-0.5,0] x [-1,1] (flat normals) with a UV sphere of radius 0.75 resting on its
// top face, centred at (0, 0.75, 0) (smooth normals, 32 slices x 16 stacks).
void make_lit_mesh(SceneMesh* mesh);

// A view-space quad at z = -1 facing the camera, wide enough to cover any frustum with a field
// of view below 170 degrees; normal +Z. Scaling it uniformly by d moves it to distance d.
void make_depth_quad(SceneMesh* mesh);

}  // namespace opal::diagnostics
