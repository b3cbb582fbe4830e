#include "common/test_meshes.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace opal::tools {

void TestMesh::append(const TestMesh& other) {
    const uint32_t base = vertex_count();
    positions.insert(positions.end(), other.positions.begin(), other.positions.end());
    normals.insert(normals.end(), other.normals.begin(), other.normals.end());
    for (uint32_t index : other.indices) indices.push_back(base + index);
}

TestMesh icosphere(int subdivisions, float radius, const float* center) {
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<double> p = {-1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0, 0, -1, t, 0, 1, t,
                             0, -1, -t, 0, 1, -t, t, 0, -1, t, 0, 1, -t, 0, -1, -t, 0, 1};
    std::vector<uint32_t> f = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,
                               11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8,
                               3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
    auto normalise = [&](uint32_t i) {
        const double l = std::sqrt(p[3 * i] * p[3 * i] + p[3 * i + 1] * p[3 * i + 1] + p[3 * i + 2] * p[3 * i + 2]);
        for (int a = 0; a < 3; ++a) p[3 * i + a] /= l;
    };
    for (uint32_t i = 0; i < 12; ++i) normalise(i);
    for (int s = 0; s < subdivisions; ++s) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> middle;
        auto midpoint = [&](uint32_t a, uint32_t b) {
            const auto key = std::make_pair(std::min(a, b), std::max(a, b));
            const auto it = middle.find(key);
            if (it != middle.end()) return it->second;
            const uint32_t i = uint32_t(p.size() / 3);
            for (int c = 0; c < 3; ++c) p.push_back(0.5 * (p[3 * a + c] + p[3 * b + c]));
            normalise(i);
            middle[key] = i;
            return i;
        };
        std::vector<uint32_t> g;
        g.reserve(f.size() * 4);
        for (size_t k = 0; k < f.size(); k += 3) {
            const uint32_t a = f[k], b = f[k + 1], c = f[k + 2];
            const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            g.insert(g.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
        }
        f.swap(g);
    }
    TestMesh mesh;
    mesh.positions.resize(p.size());
    mesh.normals.resize(p.size());
    for (size_t e = 0; e < p.size(); ++e) {
        mesh.normals[e] = float(p[e]);
        mesh.positions[e] = float(p[e] * radius + (center ? center[e % 3] : 0.0f));
    }
    mesh.indices = std::move(f);
    return mesh;
}

TestMesh ground_plane(float half_size, uint32_t cells, float height) {
    TestMesh mesh;
    const uint32_t n = cells + 1;
    for (uint32_t row = 0; row < n; ++row)
        for (uint32_t column = 0; column < n; ++column) {
            const float x = -half_size + 2.0f * half_size * float(column) / float(cells);
            const float z = -half_size + 2.0f * half_size * float(row) / float(cells);
            mesh.positions.insert(mesh.positions.end(), {x, height, z});
            mesh.normals.insert(mesh.normals.end(), {0.0f, 1.0f, 0.0f});
        }
    // Seen from +y, x to the right and z towards the viewer: (x, z) -> (x, z+1) -> (x+1, z) winds
    // counter-clockwise about +y.
    for (uint32_t row = 0; row < cells; ++row)
        for (uint32_t column = 0; column < cells; ++column) {
            const uint32_t a = row * n + column, b = a + 1, c = a + n, d = c + 1;
            mesh.indices.insert(mesh.indices.end(), {a, c, b, b, c, d});
        }
    return mesh;
}

}  // namespace opal::tools
