// Procedural meshes for tests, benchmarks and the gallery: exact, reproducible geometry whose
// transfer has closed forms (a sphere is convex; a plane under a sphere is shadowed).
#pragma once

#include <cstdint>
#include <vector>

namespace opal::tools {

struct TestMesh {
    std::vector<float> positions;  // float[3] per vertex
    std::vector<float> normals;    // float[3] per vertex, unit length
    std::vector<uint32_t> indices; // uint32[3] per triangle, counter-clockwise seen from outside
    uint32_t vertex_count() const { return uint32_t(positions.size() / 3); }
    uint32_t triangle_count() const { return uint32_t(indices.size() / 3); }
    // Appends `other` (its indices rebased onto this mesh's vertices).
    void append(const TestMesh& other);
};

// An icosphere: the icosahedron subdivided `subdivisions` times (10 * 4^s + 2 vertices),
// projected onto the sphere of `radius` about `center`; normals point outwards.
TestMesh icosphere(int subdivisions, float radius = 1.0f, const float* center = nullptr);

// A square in the plane y = height spanning [-half_size, half_size] in x and z, with
// (cells + 1)^2 vertices on a regular grid; normal +y.
TestMesh ground_plane(float half_size, uint32_t cells, float height);

}  // namespace opal::tools
