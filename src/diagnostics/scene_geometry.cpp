#include "diagnostics/scene_geometry.h"

#include <cmath>

namespace opal::diagnostics {
namespace {

void add_face(SceneMesh* mesh, const float corners[4][3], const float normal[3]) {
    const auto base = static_cast<uint32_t>(mesh->vertices.size());
    for (int i = 0; i < 4; ++i) {
        SceneVertex v{{corners[i][0], corners[i][1], corners[i][2]}, {normal[0], normal[1], normal[2]}};
        mesh->vertices.push_back(v);
    }
    const uint32_t quad[6] = {0, 1, 2, 0, 2, 3};
    for (uint32_t index : quad) mesh->indices.push_back(base + index);
}

void add_box(SceneMesh* mesh, const float lo[3], const float hi[3]) {
    // Each face lists its corners counter-clockwise seen from outside.
    const float x0 = lo[0], y0 = lo[1], z0 = lo[2], x1 = hi[0], y1 = hi[1], z1 = hi[2];
    const float faces[6][4][3] = {
        {{x1, y0, z1}, {x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}},  // +X
        {{x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0}},  // -X
        {{x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0}, {x0, y1, z0}},  // +Y
        {{x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}},  // -Y
        {{x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}},  // +Z
        {{x1, y0, z0}, {x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}},  // -Z
    };
    const float normals[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int f = 0; f < 6; ++f) add_face(mesh, faces[f], normals[f]);
}

void add_sphere(SceneMesh* mesh, const float centre[3], float radius, uint32_t slices, uint32_t stacks) {
    const auto base = static_cast<uint32_t>(mesh->vertices.size());
    const double pi = 3.14159265358979323846;
    for (uint32_t stack = 0; stack <= stacks; ++stack) {
        const double theta = pi * stack / stacks;  // from +Y down
        for (uint32_t slice = 0; slice <= slices; ++slice) {
            const double phi = 2.0 * pi * slice / slices;
            const float n[3] = {float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                                float(-std::sin(theta) * std::sin(phi))};
            SceneVertex v{{centre[0] + radius * n[0], centre[1] + radius * n[1], centre[2] + radius * n[2]},
                          {n[0], n[1], n[2]}};
            mesh->vertices.push_back(v);
        }
    }
    const uint32_t row = slices + 1;
    for (uint32_t stack = 0; stack < stacks; ++stack)
        for (uint32_t slice = 0; slice < slices; ++slice) {
            const uint32_t a = base + stack * row + slice, b = a + row, c = b + 1, d = a + 1;
            const uint32_t quad[6] = {a, b, c, a, c, d};
            for (uint32_t index : quad) mesh->indices.push_back(index);
        }
}

}  // namespace

void make_lit_mesh(SceneMesh* mesh) {
    mesh->vertices.clear();
    mesh->indices.clear();
    const float lo[3] = {-1.0f, -0.5f, -1.0f}, hi[3] = {1.0f, 0.0f, 1.0f};
    add_box(mesh, lo, hi);
    const float centre[3] = {0.0f, 0.75f, 0.0f};
    add_sphere(mesh, centre, 0.75f, 32, 16);
}

void make_depth_quad(SceneMesh* mesh) {
    mesh->vertices.clear();
    mesh->indices.clear();
    const float e = 12.0f;  // tan(85 deg) ~ 11.4
    const float corners[4][3] = {{-e, -e, -1.0f}, {e, -e, -1.0f}, {e, e, -1.0f}, {-e, e, -1.0f}};
    const float normal[3] = {0, 0, 1};
    add_face(mesh, corners, normal);
}

}  // namespace opal::diagnostics
