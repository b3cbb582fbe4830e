// Tests of the tools' mesh loaders (tools/common/mesh_io.h) on fixtures built here: OBJ text,
// glTF/GLB documents assembled with nlohmann::json, Draco streams made by Draco's own encoder.
// Known answers: counts, positions, normals (given and area-weighted), node transforms, albedo;
// and hostile input (truncations, out-of-range references, byte flips) gives errors, never a crash.
#include "common/mesh_io.h"

#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

using opal::tools::Mesh;
using opal::tools::MeshFormat;
using json = nlohmann::json;

namespace {

bool load_text(const std::string& text, MeshFormat format, Mesh* mesh, std::string* error,
               const std::string& base_dir = "") {
    return opal::tools::load_mesh_from_memory(text.data(), text.size(), format, base_dir, "fixture", mesh, error);
}

bool load_bytes(const std::vector<uint8_t>& bytes, MeshFormat format, Mesh* mesh, std::string* error) {
    return opal::tools::load_mesh_from_memory(bytes.data(), bytes.size(), format, "", "fixture", mesh, error);
}

// One triangle as its three positions, rotated so the lexicographically smallest corner comes
// first (winding kept): a vertex-order-independent description of a mesh.
using Tri = std::array<std::array<float, 3>, 3>;
std::multiset<Tri> triangles(const Mesh& m) {
    std::multiset<Tri> out;
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
        Tri tri;
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < 3; ++c) tri[k][c] = m.positions[size_t(m.indices[t * 3 + k]) * 3 + c];
        const int first = int(std::min_element(tri.begin(), tri.end()) - tri.begin());
        std::rotate(tri.begin(), tri.begin() + first, tri.end());
        out.insert(tri);
    }
    return out;
}

void expect_vec3(const float* v, float x, float y, float z, float tolerance = 1e-6f) {
    EXPECT_NEAR(v[0], x, tolerance);
    EXPECT_NEAR(v[1], y, tolerance);
    EXPECT_NEAR(v[2], z, tolerance);
}

// The unit cube [0,1]^3 with one normal per face, 6 quads: 8 positions, 6 normals -> 24
// unified vertices, 12 triangles.
const char* kCubeObj = R"(# unit cube
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
vn 0 0 -1
vn 0 0 1
vn 0 -1 0
vn 0 1 0
vn -1 0 0
vn 1 0 0
vt 0 0
f 1//1 4//1 3//1 2//1
f 5/1/2 6/1/2 7/1/2 8/1/2
f 1//3 2//3 6//3 5//3
f 4//4 8//4 7//4 3//4
f 1//5 5//5 8//5 4//5
f 2//6 3//6 7//6 6//6
)";

// Face normal (area-weighted direction) of triangle t.
std::array<double, 3> face_normal(const Mesh& m, uint32_t t) {
    const float* p0 = &m.positions[size_t(m.indices[t * 3]) * 3];
    const float* p1 = &m.positions[size_t(m.indices[t * 3 + 1]) * 3];
    const float* p2 = &m.positions[size_t(m.indices[t * 3 + 2]) * 3];
    const double a[3] = {double(p1[0]) - p0[0], double(p1[1]) - p0[1], double(p1[2]) - p0[2]};
    const double b[3] = {double(p2[0]) - p0[0], double(p2[1]) - p0[1], double(p2[2]) - p0[2]};
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Every triangle of a closed convex mesh around `centre` winds outwards (CCW seen from outside)
// and its vertices' normals point the same way.
void expect_outward(const Mesh& m, const float centre[3]) {
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
        const std::array<double, 3> n = face_normal(m, t);
        const float* p = &m.positions[size_t(m.indices[t * 3]) * 3];
        const double out = n[0] * (p[0] - centre[0]) + n[1] * (p[1] - centre[1]) + n[2] * (p[2] - centre[2]);
        EXPECT_GT(out, 0.0) << "triangle " << t << " winds inwards";
        for (int k = 0; k < 3; ++k) {
            const float* vn = &m.normals[size_t(m.indices[t * 3 + k]) * 3];
            EXPECT_GT(vn[0] * n[0] + vn[1] * n[1] + vn[2] * n[2], 0.0) << "triangle " << t << " corner " << k;
        }
    }
}

// ---- a tiny glTF writer for fixtures ----

struct GltfFixture {
    json doc = {{"asset", {{"version", "2.0"}}}};
    std::vector<uint8_t> bin;

    template <typename T>
    uint32_t add_view(const std::vector<T>& values) {
        while (bin.size() % 4) bin.push_back(0);
        const size_t offset = bin.size();
        bin.resize(offset + values.size() * sizeof(T));
        std::memcpy(bin.data() + offset, values.data(), values.size() * sizeof(T));
        doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(T)}});
        return uint32_t(doc["bufferViews"].size() - 1);
    }
    template <typename T>
    uint32_t add_accessor(const std::vector<T>& values, int component_type, const char* type, size_t count) {
        const uint32_t view = add_view(values);
        doc["accessors"].push_back({{"bufferView", view}, {"componentType", component_type}, {"type", type}, {"count", count}});
        return uint32_t(doc["accessors"].size() - 1);
    }
    void finish_buffer(const std::string& uri = "") {
        json buffer = {{"byteLength", bin.size()}};
        if (!uri.empty()) buffer["uri"] = uri;
        doc["buffers"] = json::array({buffer});
    }
    std::vector<uint8_t> glb() const {
        std::string text = doc.dump();
        while (text.size() % 4) text += ' ';
        std::vector<uint8_t> b = bin;
        while (b.size() % 4) b.push_back(0);
        std::vector<uint8_t> out;
        auto u32 = [&](uint32_t v) {
            for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
        };
        u32(0x46546C67u), u32(2), u32(uint32_t(12 + 8 + text.size() + (b.empty() ? 0 : 8 + b.size())));
        u32(uint32_t(text.size())), u32(0x4E4F534Au);
        out.insert(out.end(), text.begin(), text.end());
        if (!b.empty()) {
            u32(uint32_t(b.size())), u32(0x004E4942u);
            out.insert(out.end(), b.begin(), b.end());
        }
        return out;
    }
};

std::string base64(const std::vector<uint8_t>& data) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < data.size(); i += 3) {
        const uint32_t n = (uint32_t(data[i]) << 16) | (i + 1 < data.size() ? uint32_t(data[i + 1]) << 8 : 0) |
                           (i + 2 < data.size() ? data[i + 2] : 0);
        out += table[(n >> 18) & 63];
        out += table[(n >> 12) & 63];
        out += i + 1 < data.size() ? table[(n >> 6) & 63] : '=';
        out += i + 2 < data.size() ? table[n & 63] : '=';
    }
    return out;
}

// A unit quad in the XY plane facing +Z (CCW from +Z): positions, no normals, ubyte indices,
// a COLOR_0 of normalised ubyte RGBA. Instanced by two nodes: node 0 translates by (10, 0, 0)
// and has child node 1, which mirrors x (scale (-1, 1, 1)) and rotates 90 degrees about z.
GltfFixture quad_fixture() {
    GltfFixture g;
    const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const std::vector<uint8_t> indices = {0, 1, 2, 0, 2, 3};
    const std::vector<uint8_t> colors = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
    const uint32_t pos = g.add_accessor(positions, 5126, "VEC3", 4);
    const uint32_t idx = g.add_accessor(indices, 5121, "SCALAR", 6);
    const uint32_t col = g.add_accessor(colors, 5121, "VEC4", 4);
    g.doc["accessors"][col]["normalized"] = true;
    g.doc["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", pos}, {"COLOR_0", col}}},
                                                                  {"indices", idx}}})}}});
    const double s = std::sqrt(0.5);
    g.doc["nodes"] = json::array({{{"mesh", 0}, {"translation", {10, 0, 0}}, {"children", {1}}},
                                  {{"mesh", 0}, {"scale", {-1, 1, 1}}, {"rotation", {0, 0, s, s}}}});
    g.doc["scenes"] = json::array({{{"nodes", {0}}}});
    g.doc["scene"] = 0;
    g.finish_buffer();
    return g;
}

void expect_quad_fixture(const Mesh& m) {
    ASSERT_EQ(m.vertex_count(), 8u);
    ASSERT_EQ(m.triangle_count(), 4u);
    EXPECT_EQ(m.primitive_count, 2u);
    EXPECT_EQ(m.computed_normal_count, 8u);
    // Node 0: translated by 10 in x.
    expect_vec3(&m.positions[2 * 3], 11, 1, 0);
    // Node 1 (world = T(10) * R_z(90) * S(-1,1,1)): (1,1,0) -> S (-1,1,0) -> R (-1,-1,0) -> (9,-1,0).
    expect_vec3(&m.positions[(4 + 2) * 3], 9, -1, 0, 1e-5f);
    expect_vec3(&m.positions[(4 + 1) * 3], 10, -1, 0, 1e-5f);
    // Both instances face +Z: the mirrored one's winding was flipped to keep it CCW.
    for (uint32_t v = 0; v < 8; ++v) expect_vec3(&m.normals[v * 3], 0, 0, 1, 1e-6f);
    for (uint32_t t = 0; t < 4; ++t) EXPECT_GT(face_normal(m, t)[2], 0.0) << "triangle " << t;
    // COLOR_0 normalised ubyte, alpha dropped.
    ASSERT_EQ(m.albedos.size(), 24u);
    expect_vec3(&m.albedos[0], 1, 0, 0);
    expect_vec3(&m.albedos[1 * 3], 0, 1, 0);
    expect_vec3(&m.albedos[3 * 3], 1, 1, 1);
}

// A Draco-encoded cube (12 triangles, per-face normals) made by Draco's own encoder.
std::vector<uint8_t> draco_cube(int* position_id, int* normal_id, bool quantize) {
    Mesh cube;
    std::string error;
    EXPECT_TRUE(load_text(kCubeObj, MeshFormat::Obj, &cube, &error)) << error;
    draco::TriangleSoupMeshBuilder builder;
    builder.Start(int(cube.triangle_count()));
    const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
    const int nor = builder.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32);
    for (uint32_t t = 0; t < cube.triangle_count(); ++t) {
        const float* p[3];
        const float* n[3];
        for (int k = 0; k < 3; ++k) {
            p[k] = &cube.positions[size_t(cube.indices[t * 3 + k]) * 3];
            n[k] = &cube.normals[size_t(cube.indices[t * 3 + k]) * 3];
        }
        builder.SetAttributeValuesForFace(pos, draco::FaceIndex(t), p[0], p[1], p[2]);
        builder.SetAttributeValuesForFace(nor, draco::FaceIndex(t), n[0], n[1], n[2]);
    }
    std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
    EXPECT_TRUE(mesh);
    *position_id = int(mesh->attribute(pos)->unique_id());
    *normal_id = int(mesh->attribute(nor)->unique_id());
    draco::Encoder encoder;
    if (quantize) {
        encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
        encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, 10);
    }
    draco::EncoderBuffer buffer;
    const draco::Status status = encoder.EncodeMeshToBuffer(*mesh, &buffer);
    EXPECT_TRUE(status.ok()) << status.error_msg_string();
    return std::vector<uint8_t>(buffer.data(), buffer.data() + buffer.size());
}

std::filesystem::path temp_dir(const std::string& name) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("opal_mesh_io_" + name + "_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    return dir;
}

void write_file(const std::filesystem::path& path, const void* data, size_t size) {
    std::ofstream file(path, std::ios::binary);
    file.write(static_cast<const char*>(data), std::streamsize(size));
}

}  // namespace

// ---- OBJ ----

TEST(ToolMeshObj, CubeWithNormalsUnifiesVertexNormalPairs) {
    Mesh m;
    std::string error;
    ASSERT_TRUE(load_text(kCubeObj, MeshFormat::Obj, &m, &error)) << error;
    EXPECT_EQ(m.vertex_count(), 24u);  // 6 faces x 4 (position, normal) pairs
    EXPECT_EQ(m.triangle_count(), 12u);
    EXPECT_EQ(m.computed_normal_count, 0u);
    EXPECT_TRUE(m.albedos.empty());
    const float centre[3] = {0.5f, 0.5f, 0.5f};
    expect_outward(m, centre);
    // The first face (z = 0) keeps its normal (0, 0, -1) on all four corners.
    for (int k = 0; k < 6; ++k) expect_vec3(&m.normals[size_t(m.indices[k]) * 3], 0, 0, -1);
}

TEST(ToolMeshObj, NegativeIndicesMatchPositiveOnes) {
    const std::string relative = R"(v 0 0 0
v 2 0 0
v 2 2 0
v 0 2 0
vn 0 0 1
f -4//-1 -3//-1 -2//-1 -1//-1
)";
    const std::string absolute = R"(v 0 0 0
v 2 0 0
v 2 2 0
v 0 2 0
vn 0 0 1
f 1//1 2//1 3//1 4//1
)";
    Mesh a, b;
    std::string error;
    ASSERT_TRUE(load_text(relative, MeshFormat::Obj, &a, &error)) << error;
    ASSERT_TRUE(load_text(absolute, MeshFormat::Obj, &b, &error)) << error;
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.indices, b.indices);
    EXPECT_EQ(a.normals, b.normals);
    EXPECT_EQ(a.vertex_count(), 4u);
    EXPECT_EQ(a.triangle_count(), 2u);  // the quad, fan-triangulated
}

TEST(ToolMeshObj, AreaWeightedNormalsWhenMissing) {
    // Two triangles sharing vertex 0: one in the z = 0 plane with area 2 (normal +z), one in
    // the x = 0 plane with area 0.5 (normal +x). Vertex 0's normal is (0.5, 0, 2) normalised.
    const std::string text = R"(v 0 0 0
v 2 0 0
v 0 2 0
v 0 0 1
v 0 -1 0
f 1 2 3
f 1 4 5
)";
    Mesh m;
    std::string error;
    ASSERT_TRUE(load_text(text, MeshFormat::Obj, &m, &error)) << error;
    ASSERT_EQ(m.vertex_count(), 5u);
    EXPECT_EQ(m.computed_normal_count, 5u);
    const float len = std::sqrt(0.25f + 4.0f);
    expect_vec3(&m.normals[0], 0.5f / len, 0, 2.0f / len, 1e-6f);
    expect_vec3(&m.normals[1 * 3], 0, 0, 1);
    // Face 2: (0,0,0), (0,0,1), (0,-1,0): e1 = (0,0,1), e2 = (0,-1,0), e1 x e2 = (1,0,0).
    expect_vec3(&m.normals[3 * 3], 1, 0, 0);
}

TEST(ToolMeshObj, VertexColoursBecomeAlbedoAndPolygonsAreFanned) {
    const std::string text = "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0.5 1.5 0 2 -1 0.5\nv 0 1 0 0.5 0.5 0.5\n"
                             "f 1 2 3 4 5\n";
    Mesh m;
    std::string error;
    ASSERT_TRUE(load_text(text, MeshFormat::Obj, &m, &error)) << error;
    EXPECT_EQ(m.triangle_count(), 3u);
    const std::vector<uint32_t> fan = {0, 1, 2, 0, 2, 3, 0, 3, 4};
    EXPECT_EQ(m.indices, fan);
    ASSERT_EQ(m.albedos.size(), 15u);
    expect_vec3(&m.albedos[0], 1, 0, 0);
    expect_vec3(&m.albedos[3 * 3], 1, 0, 0.5f);  // clamped into [0, 1]
    for (uint32_t v = 0; v < 5; ++v) expect_vec3(&m.normals[v * 3], 0, 0, 1);
}

TEST(ToolMeshObj, WriteObjRoundTrips) {
    Mesh a, b;
    std::string error;
    ASSERT_TRUE(load_text(kCubeObj, MeshFormat::Obj, &a, &error)) << error;
    const std::filesystem::path path = temp_dir("write") / "cube.obj";
    ASSERT_TRUE(opal::tools::write_obj(path.string(), a, &error)) << error;
    ASSERT_TRUE(opal::tools::load_mesh(path.string(), &b, &error)) << error;
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.normals, b.normals);
    EXPECT_EQ(a.indices, b.indices);
    std::filesystem::remove_all(path.parent_path());
}

TEST(ToolMeshObj, MalformedFilesGiveErrors) {
    const char* cases[][2] = {
        {"v 0 0 0\nv 1 0 0\nf 1 2 3\n", "vertex index 3 is out of range"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "vertex index 0 is out of range"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n", "vertex index -4 is out of range"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n", "normal index 1 is out of range"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "at least 3 corners"},
        {"v 0 zero 0\n", "is not a number"},
        {"v 0 0\n", "needs 3 coordinates"},
        {"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "non-finite position"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -\n", "sign without digits"},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3x\n", "malformed face corner"},
        {"# nothing\n", "no triangles"},
        {"", "no triangles"},
    };
    for (const auto& c : cases) {
        Mesh m;
        m.positions = {42.0f};
        std::string error;
        EXPECT_FALSE(load_text(c[0], MeshFormat::Obj, &m, &error)) << c[0];
        EXPECT_NE(error.find(c[1]), std::string::npos) << "input:\n" << c[0] << "error: " << error;
        EXPECT_EQ(m.positions, std::vector<float>{42.0f}) << "the mesh changed on failure";
    }
}

// ---- glTF / GLB ----

TEST(ToolMeshGltf, GlbNodeTransformsMirrorAndColours) {
    Mesh m;
    std::string error;
    ASSERT_TRUE(load_bytes(quad_fixture().glb(), MeshFormat::Glb, &m, &error)) << error;
    expect_quad_fixture(m);
}

TEST(ToolMeshGltf, MaterialOnlyRequiredExtensionsAreAccepted) {
    GltfFixture g = quad_fixture();
    g.doc["extensionsRequired"] = {"EXT_texture_webp", "KHR_materials_clearcoat", "KHR_mesh_quantization"};
    Mesh m;
    std::string error;
    ASSERT_TRUE(load_bytes(g.glb(), MeshFormat::Glb, &m, &error)) << error;
    expect_quad_fixture(m);
}

TEST(ToolMeshGltf, DataUriAndExternalBufferGiveTheSameMesh) {
    GltfFixture g = quad_fixture();
    g.finish_buffer("data:application/octet-stream;base64," + base64(g.bin));
    Mesh a;
    std::string error;
    ASSERT_TRUE(load_text(g.doc.dump(), MeshFormat::Gltf, &a, &error)) << error;
    expect_quad_fixture(a);

    const std::filesystem::path dir = temp_dir("external");
    write_file(dir / "quad data.bin", g.bin.data(), g.bin.size());
    g.finish_buffer("quad%20data.bin");
    const std::string text = g.doc.dump();
    write_file(dir / "quad.gltf", text.data(), text.size());
    Mesh b;
    ASSERT_TRUE(opal::tools::load_mesh((dir / "quad.gltf").string(), &b, &error)) << error;
    expect_quad_fixture(b);
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.indices, b.indices);
    // In memory without a folder, the external URI is refused.
    Mesh c;
    EXPECT_FALSE(load_text(text, MeshFormat::Gltf, &c, &error));
    EXPECT_NE(error.find("no folder to resolve"), std::string::npos) << error;
    std::filesystem::remove_all(dir);
}

TEST(ToolMeshGltf, GivenNormalsTransformByTheInverseTranspose) {
    // A triangle with normal (1, 1, 0)/sqrt2 under scale (2, 1, 1): the inverse transpose maps it
    // to (0.5, 1, 0) normalised, not (2, 1, 0).
    GltfFixture g;
    const std::vector<float> positions = {0, 0, 0, 0, 0, 1, 1, -1, 0};
    const float s = std::sqrt(0.5f);
    const std::vector<float> normals = {s, s, 0, s, s, 0, s, s, 0};
    const uint32_t pos = g.add_accessor(positions, 5126, "VEC3", 3);
    const uint32_t nor = g.add_accessor(normals, 5126, "VEC3", 3);
    g.doc["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", pos}, {"NORMAL", nor}}}}})}}});
    g.doc["nodes"] = json::array({{{"mesh", 0}, {"matrix", {2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}}}});
    g.finish_buffer();
    Mesh m;
    std::string error;
    ASSERT_TRUE(load_bytes(g.glb(), MeshFormat::Glb, &m, &error)) << error;
    ASSERT_EQ(m.vertex_count(), 3u);
    EXPECT_EQ(m.computed_normal_count, 0u);
    const float len = std::sqrt(1.25f);
    for (uint32_t v = 0; v < 3; ++v) expect_vec3(&m.normals[v * 3], 0.5f / len, 1.0f / len, 0);
    expect_vec3(&m.positions[2 * 3], 2, -1, 0);
    EXPECT_TRUE(m.albedos.empty());
}

TEST(ToolMeshGltf, StridedInterleavedAttributesStripsAndSkippedLines) {
    // Interleaved position + normal (stride 24), a triangle strip of 4 vertices (2 triangles),
    // and a LINES primitive that must be skipped.
    GltfFixture g;
    const std::vector<float> interleaved = {0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1, 1, 1, 0, 0, 0, 1};
    const uint32_t view = g.add_view(interleaved);
    g.doc["bufferViews"][view]["byteStride"] = 24;
    g.doc["accessors"] = json::array({{{"bufferView", view}, {"componentType", 5126}, {"type", "VEC3"}, {"count", 4}},
                                      {{"bufferView", view}, {"byteOffset", 12}, {"componentType", 5126}, {"type", "VEC3"},
                                       {"count", 4}}});
    g.doc["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"mode", 5}},
                                                                {{"attributes", {{"POSITION", 0}}}, {"mode", 1}}})}}});
    g.finish_buffer();
    Mesh m;
    std::string error;
    ASSERT_TRUE(load_bytes(g.glb(), MeshFormat::Glb, &m, &error)) << error;  // no nodes: meshes untransformed
    ASSERT_EQ(m.vertex_count(), 4u);
    ASSERT_EQ(m.triangle_count(), 2u);
    EXPECT_EQ(m.primitive_count, 1u);
    const std::vector<uint32_t> strip = {0, 1, 2, 2, 1, 3};
    EXPECT_EQ(m.indices, strip);
    for (uint32_t t = 0; t < 2; ++t) EXPECT_GT(face_normal(m, t)[2], 0.0);
    expect_vec3(&m.positions[3 * 3], 1, 1, 0);
    expect_vec3(&m.normals[3 * 3], 0, 0, 1);
}

TEST(ToolMeshGltf, DracoCompressedPrimitiveRoundTripsThroughDracosEncoder) {
    Mesh reference;
    std::string error;
    ASSERT_TRUE(load_text(kCubeObj, MeshFormat::Obj, &reference, &error)) << error;
    for (bool quantize : {false, true}) {
        SCOPED_TRACE(quantize ? "quantised" : "lossless");
        int position_id = -1, normal_id = -1;
        const std::vector<uint8_t> drc = draco_cube(&position_id, &normal_id, quantize);
        GltfFixture g;
        const uint32_t view = g.add_view(drc);
        // The accessors describe the decoded data and have no bufferView (as the extension says).
        g.doc["accessors"] = json::array({{{"componentType", 5126}, {"type", "VEC3"}, {"count", 24}},
                                          {{"componentType", 5126}, {"type", "VEC3"}, {"count", 24}},
                                          {{"componentType", 5125}, {"type", "SCALAR"}, {"count", 36}}});
        g.doc["meshes"] = json::array({{{"primitives",
                                         json::array({{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}},
                                                       {"indices", 2},
                                                       {"extensions", {{"KHR_draco_mesh_compression",
                                                                        {{"bufferView", view},
                                                                         {"attributes", {{"POSITION", position_id},
                                                                                         {"NORMAL", normal_id}}}}}}}}})}}});
        g.doc["nodes"] = json::array({{{"mesh", 0}}});
        g.doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
        g.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
        g.finish_buffer();
        Mesh m;
        ASSERT_TRUE(load_bytes(g.glb(), MeshFormat::Glb, &m, &error)) << error;
        EXPECT_EQ(m.draco_primitive_count, 1u);
        EXPECT_EQ(m.vertex_count(), 24u);
        EXPECT_EQ(m.triangle_count(), 12u);
        const float centre[3] = {0.5f, 0.5f, 0.5f};
        expect_outward(m, centre);
        if (!quantize) {
            EXPECT_EQ(triangles(m), triangles(reference));  // the same triangles, bit for bit
        } else {
            // 14-bit positions over a range of 1: within 2^-14 of the cube's corners.
            for (float p : m.positions) EXPECT_NEAR(p, std::round(p), 1.0 / 16384) << p;
        }
        // A .drc file of the same stream gives the same mesh.
        Mesh d;
        ASSERT_TRUE(load_bytes(drc, MeshFormat::Draco, &d, &error)) << error;
        EXPECT_EQ(d.positions, m.positions);
        EXPECT_EQ(d.indices, m.indices);
        EXPECT_EQ(d.normals, m.normals);
    }
}

namespace {
// Loads a modified quad fixture's GLB and expects an error containing `expected`.
void expect_glb_error(const std::function<void(GltfFixture&)>& modify, const std::string& expected) {
    GltfFixture g = quad_fixture();
    modify(g);
    Mesh m;
    std::string error;
    EXPECT_FALSE(load_bytes(g.glb(), MeshFormat::Glb, &m, &error)) << "expected: " << expected;
    EXPECT_NE(error.find(expected), std::string::npos) << "expected \"" << expected << "\" in: " << error;
    EXPECT_EQ(m.vertex_count(), 0u);
}
}  // namespace

TEST(ToolMeshGltf, HostileDocumentsGiveNamedErrors) {
    expect_glb_error([](GltfFixture& g) { g.doc["accessors"][0]["count"] = 5; }, "accessors[0] (5 elements");
    expect_glb_error([](GltfFixture& g) { g.doc["accessors"][0]["byteOffset"] = 1u << 31; }, "accessors[0]");
    expect_glb_error([](GltfFixture& g) { g.doc["bufferViews"][1]["byteLength"] = 1000; }, "bufferViews[1]");
    expect_glb_error([](GltfFixture& g) { g.doc["bufferViews"][1]["byteOffset"] = uint64_t(-8); }, "bufferViews[1]");
    expect_glb_error([](GltfFixture& g) { g.doc["accessors"][0]["bufferView"] = 99; }, "bufferViews[99] of 3");
    expect_glb_error([](GltfFixture& g) { g.doc["meshes"][0]["primitives"][0]["indices"] = -1; }, "non-negative");
    expect_glb_error([](GltfFixture& g) { g.doc["accessors"][0]["type"] = "MAT4"; }, "not valid for");
    expect_glb_error([](GltfFixture& g) { g.doc["accessors"][1]["componentType"] = 5126; }, "unsigned integer");
    expect_glb_error([](GltfFixture& g) { g.doc["accessors"][0]["sparse"] = json::object(); }, "sparse");
    expect_glb_error([](GltfFixture& g) { g.doc["nodes"][1]["children"] = {0}; }, "cycle");
    expect_glb_error([](GltfFixture& g) { g.doc["nodes"][0]["children"] = {7}; }, "nodes[7] of 2");
    expect_glb_error([](GltfFixture& g) { g.doc["nodes"][0]["matrix"] = {1, 2, 3}; }, "array of 16 numbers");
    expect_glb_error([](GltfFixture& g) { g.doc["scene"] = 3; }, "scenes[3] of 1");
    expect_glb_error([](GltfFixture& g) { g.doc["asset"]["version"] = "1.0"; }, "glTF 2.x");
    expect_glb_error([](GltfFixture& g) { g.doc["extensionsRequired"] = {"EXT_meshopt_compression"}; },
                     "EXT_meshopt_compression");
    expect_glb_error([](GltfFixture& g) { g.doc["extensionsRequired"] = {"EXT_mesh_gpu_instancing"}; },
                     "EXT_mesh_gpu_instancing");
    expect_glb_error([](GltfFixture& g) { g.doc["buffers"][0]["byteLength"] = 100000; }, "fewer than its byteLength");
    expect_glb_error([](GltfFixture& g) { g.doc["buffers"][0]["uri"] = "http://example.invalid/x.bin"; },
                     "not supported");
    expect_glb_error([](GltfFixture& g) { g.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@@@"; },
                     "invalid base64");
    expect_glb_error(
        [](GltfFixture& g) {
            g.bin[48 + 2] = 9;  // an index byte (indices follow the 48 position bytes): vertex 9 of 4
        },
        "index 9 is out of range (4 vertices)");
    expect_glb_error(
        [](GltfFixture& g) {
            const float nan = std::nanf("");
            std::memcpy(g.bin.data(), &nan, 4);
        },
        "non-finite position");
    expect_glb_error(
        [](GltfFixture& g) {
            g.doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"] = {
                {"bufferView", 0}, {"attributes", {{"POSITION", 0}}}};
        },
        "not Draco data");
    expect_glb_error([](GltfFixture& g) { g.doc["meshes"][0]["primitives"][0]["mode"] = 0; }, "no triangles");
}

TEST(ToolMeshGltf, TruncatedAndCorruptedFilesNeverCrash) {
    const std::vector<uint8_t> glb = quad_fixture().glb();
    Mesh m;
    std::string error;
    // Every proper prefix fails (the JSON or the binary chunk is cut) with a message.
    for (size_t size = 0; size < glb.size(); ++size) {
        std::vector<uint8_t> prefix(glb.begin(), glb.begin() + ptrdiff_t(size));
        error.clear();
        EXPECT_FALSE(load_bytes(prefix, MeshFormat::Glb, &m, &error)) << "prefix of " << size << " bytes";
        EXPECT_FALSE(error.empty());
    }
    // Byte flips anywhere: success or a clean error, never a crash (run under ASan).
    uint64_t state = 12345;
    for (int trial = 0; trial < 3000; ++trial) {
        std::vector<uint8_t> bad = glb;
        for (int flips = 0; flips < 3; ++flips) {
            state = state * 6364136223846793005ull + 1442695040888963407ull;
            bad[(state >> 33) % bad.size()] ^= uint8_t(1u << ((state >> 20) & 7));
        }
        Mesh out;
        if (load_bytes(bad, MeshFormat::Glb, &out, &error)) {
            EXPECT_EQ(out.indices.size() % 3, 0u);
            for (uint32_t i : out.indices) ASSERT_LT(i, out.vertex_count());
            EXPECT_EQ(out.normals.size(), out.positions.size());
        }
    }
    // Draco streams cut or flipped.
    int position_id = 0, normal_id = 0;
    const std::vector<uint8_t> drc = draco_cube(&position_id, &normal_id, true);
    for (size_t size = 0; size < drc.size(); ++size) {
        std::vector<uint8_t> prefix(drc.begin(), drc.begin() + ptrdiff_t(size));
        Mesh out;
        if (load_bytes(prefix, MeshFormat::Draco, &out, &error)) {
            for (uint32_t i : out.indices) ASSERT_LT(i, out.vertex_count());
        }
    }
    for (int trial = 0; trial < 2000; ++trial) {
        std::vector<uint8_t> bad = drc;
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        bad[(state >> 33) % bad.size()] ^= uint8_t(1u << ((state >> 20) & 7));
        Mesh out;
        if (load_bytes(bad, MeshFormat::Draco, &out, &error)) {
            for (uint32_t i : out.indices) ASSERT_LT(i, out.vertex_count());
        }
    }
    // Not glTF at all.
    const std::string junk = "this is not a glb file at all";
    EXPECT_FALSE(load_text(junk, MeshFormat::Glb, &m, &error));
    EXPECT_NE(error.find("bad magic"), std::string::npos) << error;
    EXPECT_FALSE(load_text("{\"asset\": ", MeshFormat::Gltf, &m, &error));
    EXPECT_NE(error.find("malformed"), std::string::npos) << error;
    EXPECT_FALSE(load_text(junk, MeshFormat::Draco, &m, &error));
    EXPECT_NE(error.find("Draco"), std::string::npos) << error;
}

TEST(ToolMeshFiles, FormatsByExtensionAndMissingFiles) {
    MeshFormat f;
    EXPECT_TRUE(opal::tools::mesh_format_from_path("a/b.GLTF", &f));
    EXPECT_EQ(f, MeshFormat::Gltf);
    EXPECT_TRUE(opal::tools::mesh_format_from_path("x.glb", &f));
    EXPECT_EQ(f, MeshFormat::Glb);
    EXPECT_TRUE(opal::tools::mesh_format_from_path("x.drc", &f));
    EXPECT_EQ(f, MeshFormat::Draco);
    EXPECT_TRUE(opal::tools::mesh_format_from_path("x.Obj", &f));
    EXPECT_EQ(f, MeshFormat::Obj);
    EXPECT_FALSE(opal::tools::mesh_format_from_path("x.ply", &f));
    EXPECT_FALSE(opal::tools::mesh_format_from_path("dir.obj/x", &f));
    Mesh m;
    std::string error;
    EXPECT_FALSE(opal::tools::load_mesh("/nonexistent/file.obj", &m, &error));
    EXPECT_NE(error.find("cannot open /nonexistent/file.obj"), std::string::npos) << error;
    EXPECT_FALSE(opal::tools::load_mesh("mesh.stl", &m, &error));
    EXPECT_NE(error.find("unknown mesh format"), std::string::npos) << error;
}
