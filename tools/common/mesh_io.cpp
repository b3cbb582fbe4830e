// Mesh loaders (see mesh_io.h). Every parser throws LoadError internally; the public functions
// catch it (and std::bad_alloc, and anything the JSON or Draco libraries throw) and return false.
#include "common/mesh_io.h"

#include <draco/compression/decode.h>
#include <draco/mesh/mesh.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <unordered_map>

namespace opal::tools {
namespace {

using json = nlohmann::json;

struct LoadError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& message) { throw LoadError(message); }

// Most vertices and triangle corners one mesh may have (indices stay below 2^31).
constexpr uint64_t kMaxElements = uint64_t(1) << 31;

bool read_file(const std::string& path, std::vector<uint8_t>* bytes, std::string* error) {
    std::ifstream file(path, std::ios::binary);
    if (!file) return *error = "cannot open " + path + ": " + std::strerror(errno), false;
    file.seekg(0, std::ios::end);
    const std::streamoff size = file.tellg();
    if (size < 0) return *error = "cannot read " + path, false;
    file.seekg(0, std::ios::beg);
    bytes->resize(size_t(size));
    if (size > 0 && !file.read(reinterpret_cast<char*>(bytes->data()), size))
        return *error = "cannot read " + path, false;
    return true;
}

// ---- the merged output mesh ------------------------------------------------------------------

// 4x4 column-major affine transform, as glTF stores it.
using Mat4 = std::array<double, 16>;
constexpr Mat4 kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

Mat4 multiply(const Mat4& a, const Mat4& b) {
    Mat4 r{};
    for (int c = 0; c < 4; ++c)
        for (int row = 0; row < 4; ++row) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
            r[c * 4 + row] = s;
        }
    return r;
}

// One primitive's data before merging: positions (3 per vertex), optional normals and colours
// (3 per vertex, empty = absent), triangles as local indices.
struct Primitive {
    std::vector<float> positions, normals, colors;
    std::vector<uint32_t> indices;
};

class MeshBuilder {
public:
    void add(const Primitive& p, const Mat4& m, const std::string& where) {
        const uint64_t base = positions_.size() / 3, count = p.positions.size() / 3;
        if (base + count > kMaxElements) fail(where + ": the mesh has more than 2^31 vertices");
        if (indices_.size() + p.indices.size() > kMaxElements)
            fail(where + ": the mesh has more than 2^31 triangle corners");
        // Normals transform by the inverse transpose of the upper 3x3 (its cofactor matrix,
        // up to the determinant's scale, which the normalisation removes; its sign matters).
        const double a = m[0], b = m[4], c = m[8], d = m[1], e = m[5], f = m[9], g = m[2], h = m[6], i = m[10];
        const double cof[9] = {e * i - f * h, f * g - d * i, d * h - e * g,   // row 0 of cofactor
                               c * h - b * i, a * i - c * g, b * g - a * h,
                               b * f - c * e, c * d - a * f, a * e - b * d};
        const double det = a * cof[0] + b * cof[1] + c * cof[2];
        const double sign = det < 0 ? -1.0 : 1.0;
        for (uint64_t v = 0; v < count; ++v) {
            const float* q = &p.positions[v * 3];
            for (int r = 0; r < 3; ++r) {
                const double x = m[r] * q[0] + m[4 + r] * q[1] + m[8 + r] * q[2] + m[12 + r];
                if (!std::isfinite(x) || std::fabs(x) > std::numeric_limits<float>::max())
                    fail(where + ": vertex " + std::to_string(v) + " has a non-finite position");
                positions_.push_back(float(x));
            }
            bool usable = false;
            float n[3] = {0, 0, 0};
            if (!p.normals.empty()) {
                const float* s = &p.normals[v * 3];
                double t[3], len2 = 0;
                for (int r = 0; r < 3; ++r) {
                    t[r] = sign * (cof[r * 3] * s[0] + cof[r * 3 + 1] * s[1] + cof[r * 3 + 2] * s[2]);
                    len2 += t[r] * t[r];
                }
                if (std::isfinite(len2) && len2 > 1e-30) {
                    const double inv = 1.0 / std::sqrt(len2);
                    for (int r = 0; r < 3; ++r) n[r] = float(t[r] * inv);
                    usable = std::isfinite(n[0]) && std::isfinite(n[1]) && std::isfinite(n[2]);
                }
            }
            normals_.insert(normals_.end(), n, n + 3);
            has_normal_.push_back(usable);
            if (!p.colors.empty()) {
                any_color_ = true;
                for (int r = 0; r < 3; ++r) {
                    const float x = p.colors[v * 3 + r];
                    colors_.push_back(std::isfinite(x) ? std::clamp(x, 0.0f, 1.0f) : 1.0f);
                }
            } else {
                colors_.insert(colors_.end(), {1.0f, 1.0f, 1.0f});
            }
        }
        const bool flip = det < 0;
        for (size_t t = 0; t + 2 < p.indices.size(); t += 3) {
            uint32_t tri[3] = {p.indices[t], p.indices[t + 1], p.indices[t + 2]};
            if (flip) std::swap(tri[1], tri[2]);
            for (uint32_t k : tri) {
                if (k >= count)
                    fail(where + ": triangle " + std::to_string(t / 3) + " uses vertex " + std::to_string(k) +
                         " of " + std::to_string(count));
                indices_.push_back(uint32_t(base + k));
            }
        }
        ++primitives_;
    }

    void count_draco() { ++draco_; }

    void finish(const std::string& name, Mesh* mesh) {
        if (positions_.empty() || indices_.empty()) fail(name + ": no triangles found");
        const size_t vertices = positions_.size() / 3;
        // Area-weighted normals (the unnormalised cross product is twice the area) for the
        // vertices without a usable one.
        uint32_t computed = 0;
        std::vector<double> sum;
        for (size_t v = 0; v < vertices; ++v)
            if (!has_normal_[v]) {
                sum.assign(vertices * 3, 0.0);
                break;
            }
        if (!sum.empty()) {
            for (size_t t = 0; t < indices_.size(); t += 3) {
                const float* p0 = &positions_[size_t(indices_[t]) * 3];
                const float* p1 = &positions_[size_t(indices_[t + 1]) * 3];
                const float* p2 = &positions_[size_t(indices_[t + 2]) * 3];
                const double e1[3] = {double(p1[0]) - p0[0], double(p1[1]) - p0[1], double(p1[2]) - p0[2]};
                const double e2[3] = {double(p2[0]) - p0[0], double(p2[1]) - p0[1], double(p2[2]) - p0[2]};
                const double cr[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                                      e1[0] * e2[1] - e1[1] * e2[0]};
                for (int k = 0; k < 3; ++k)
                    for (int r = 0; r < 3; ++r) sum[size_t(indices_[t + k]) * 3 + r] += cr[r];
            }
            for (size_t v = 0; v < vertices; ++v) {
                if (has_normal_[v]) continue;
                ++computed;
                const double* s = &sum[v * 3];
                const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
                float* n = &normals_[v * 3];
                if (len > 0 && std::isfinite(len)) {
                    for (int r = 0; r < 3; ++r) n[r] = float(s[r] / len);
                } else {
                    n[0] = 0, n[1] = 0, n[2] = 1;
                }
            }
        }
        Mesh out;
        out.positions = std::move(positions_);
        out.normals = std::move(normals_);
        if (any_color_) out.albedos = std::move(colors_);
        out.indices = std::move(indices_);
        out.primitive_count = primitives_;
        out.draco_primitive_count = draco_;
        out.computed_normal_count = computed;
        *mesh = std::move(out);
    }

private:
    std::vector<float> positions_, normals_, colors_;
    std::vector<uint8_t> has_normal_;
    std::vector<uint32_t> indices_;
    bool any_color_ = false;
    uint32_t primitives_ = 0, draco_ = 0;
};

// ---- Draco -----------------------------------------------------------------------------------

// Reads one Draco attribute (by unique id, or the named POSITION/NORMAL/COLOR one when id < 0)
// as 3 floats per point; returns false when the mesh lacks it.
bool draco_attribute(const draco::Mesh& mesh, const draco::PointAttribute* att, const std::string& what,
                     const std::string& where, std::vector<float>* out) {
    if (!att) return false;
    if (att->num_components() < 1) fail(where + ": Draco attribute " + what + " has no components");
    const uint32_t points = mesh.num_points();
    out->assign(size_t(points) * 3, 0.0f);
    for (uint32_t p = 0; p < points; ++p) {
        const draco::AttributeValueIndex index = att->mapped_index(draco::PointIndex(p));
        if (index.value() >= att->size())
            fail(where + ": Draco attribute " + what + " maps point " + std::to_string(p) + " out of range");
        float value[4] = {0, 0, 0, 0};
        if (!att->ConvertValue<float>(index, 4, value))
            fail(where + ": Draco attribute " + what + " cannot be read as floats");
        std::copy(value, value + 3, out->data() + size_t(p) * 3);
    }
    return true;
}

std::unique_ptr<draco::Mesh> decode_draco(const uint8_t* data, size_t size, const std::string& where) {
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(data), size);
    auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
    if (!type.ok()) fail(where + ": not Draco data (" + type.status().error_msg_string() + ")");
    if (type.value() != draco::TRIANGULAR_MESH) fail(where + ": the Draco data is a point cloud, not a triangle mesh");
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
    if (!decoded.ok()) fail(where + ": Draco decoding failed (" + decoded.status().error_msg_string() + ")");
    std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
    if (!mesh) fail(where + ": Draco decoding failed");
    if (uint64_t(mesh->num_points()) > kMaxElements || uint64_t(mesh->num_faces()) * 3 > kMaxElements)
        fail(where + ": the Draco mesh is too large");
    return mesh;
}

void draco_faces(const draco::Mesh& mesh, Primitive* p) {
    p->indices.resize(size_t(mesh.num_faces()) * 3);
    for (uint32_t f = 0; f < mesh.num_faces(); ++f) {
        const draco::Mesh::Face& face = mesh.face(draco::FaceIndex(f));
        for (int k = 0; k < 3; ++k) p->indices[size_t(f) * 3 + k] = face[k].value();
    }
}

void load_drc(const uint8_t* data, size_t size, const std::string& name, MeshBuilder* builder) {
    std::unique_ptr<draco::Mesh> mesh = decode_draco(data, size, name);
    Primitive p;
    if (!draco_attribute(*mesh, mesh->GetNamedAttribute(draco::GeometryAttribute::POSITION), "POSITION", name,
                         &p.positions))
        fail(name + ": the Draco mesh has no POSITION attribute");
    draco_attribute(*mesh, mesh->GetNamedAttribute(draco::GeometryAttribute::NORMAL), "NORMAL", name, &p.normals);
    draco_attribute(*mesh, mesh->GetNamedAttribute(draco::GeometryAttribute::COLOR), "COLOR", name, &p.colors);
    draco_faces(*mesh, &p);
    builder->add(p, kIdentity, name);
    builder->count_draco();
}

// ---- glTF 2.0 --------------------------------------------------------------------------------

// Checked JSON access: every failure names the element ("accessors[3].count").
const json& member(const json& obj, const char* key, const std::string& where) {
    auto it = obj.find(key);
    if (it == obj.end()) fail(where + "." + key + " is missing");
    return *it;
}

uint64_t as_uint(const json& value, const std::string& where) {
    if (value.is_number_unsigned()) return value.get<uint64_t>();
    if (value.is_number_integer() && value.get<int64_t>() >= 0) return uint64_t(value.get<int64_t>());
    fail(where + " must be a non-negative integer");
}

uint64_t uint_or(const json& obj, const char* key, uint64_t fallback, const std::string& where) {
    auto it = obj.find(key);
    return it == obj.end() ? fallback : as_uint(*it, where + "." + key);
}

const json& array_element(const json& doc, const char* array, uint64_t index, const std::string& where) {
    auto it = doc.find(array);
    if (it == doc.end() || !it->is_array()) fail(where + " refers to " + array + "[" + std::to_string(index) +
                                                 "] but the file has no " + array + " array");
    if (index >= it->size())
        fail(where + " refers to " + array + "[" + std::to_string(index) + "] of " + std::to_string(it->size()));
    const json& element = (*it)[size_t(index)];
    if (!element.is_object()) fail(std::string(array) + "[" + std::to_string(index) + "] is not an object");
    return element;
}

std::vector<uint8_t> base64_decode(const std::string& text, size_t begin, const std::string& where) {
    auto value = [](char ch) -> int {
        if (ch >= 'A' && ch <= 'Z') return ch - 'A';
        if (ch >= 'a' && ch <= 'z') return ch - 'a' + 26;
        if (ch >= '0' && ch <= '9') return ch - '0' + 52;
        if (ch == '+' || ch == '-') return 62;
        if (ch == '/' || ch == '_') return 63;
        return -1;
    };
    std::vector<uint8_t> out;
    out.reserve((text.size() - begin) / 4 * 3 + 3);
    uint32_t bits = 0;
    int count = 0;
    size_t i = begin;
    for (; i < text.size() && text[i] != '='; ++i) {
        const int v = value(text[i]);
        if (v < 0) fail(where + ": invalid base64 character at offset " + std::to_string(i));
        bits = (bits << 6) | uint32_t(v);
        if (++count == 4) {
            out.push_back(uint8_t(bits >> 16)), out.push_back(uint8_t(bits >> 8)), out.push_back(uint8_t(bits));
            bits = 0, count = 0;
        }
    }
    for (; i < text.size(); ++i)
        if (text[i] != '=') fail(where + ": base64 data continues after its padding");
    if (count == 1) fail(where + ": truncated base64 data");
    if (count == 2) out.push_back(uint8_t(bits >> 4));
    if (count == 3) out.push_back(uint8_t(bits >> 10)), out.push_back(uint8_t(bits >> 2));
    return out;
}

std::string percent_decode(const std::string& uri, const std::string& where) {
    std::string out;
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] != '%') {
            out += uri[i];
            continue;
        }
        if (i + 2 >= uri.size() || !std::isxdigit(uint8_t(uri[i + 1])) || !std::isxdigit(uint8_t(uri[i + 2])))
            fail(where + ": malformed percent escape in the URI");
        out += char(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
        i += 2;
    }
    if (out.find('\0') != std::string::npos) fail(where + ": the URI contains a NUL byte");
    return out;
}

class Gltf {
public:
    Gltf(const std::string& name, const std::string& base_dir, MeshBuilder* builder)
        : name_(name), base_dir_(base_dir), builder_(builder) {}

    void load(const char* text, size_t size, const uint8_t* bin, size_t bin_size, bool has_bin) {
        doc_ = json::parse(text, text + size, nullptr, false);
        if (doc_.is_discarded() || !doc_.is_object()) fail(name_ + ": the glTF JSON is malformed");
        bin_.assign(bin, bin + bin_size);
        has_bin_ = has_bin;
        const json& asset = member(doc_, "asset", name_);
        if (!asset.is_object()) fail(name_ + ": asset is not an object");
        const json& version = member(asset, "version", name_ + ": asset");
        if (!version.is_string() || version.get<std::string>().rfind("2.", 0) != 0)
            fail(name_ + ": only glTF 2.x is supported (asset.version)");
        if (auto it = doc_.find("extensionsRequired"); it != doc_.end()) {
            if (!it->is_array()) fail(name_ + ": extensionsRequired is not an array");
            for (const json& e : *it)
                if (!e.is_string() || !geometry_safe_extension(e.get<std::string>()))
                    fail(name_ + ": required extension " + (e.is_string() ? e.get<std::string>() : e.dump()) +
                         " is not supported");
        }
        buffers_.resize(array_size("buffers"));
        loaded_.assign(buffers_.size(), false);
        const size_t mesh_count = array_size("meshes");
        const size_t node_count = array_size("nodes");
        if (node_count == 0) {
            for (size_t m = 0; m < mesh_count; ++m) load_mesh(m, kIdentity);
            return;
        }
        std::vector<uint64_t> roots;
        if (array_size("scenes") > 0) {
            const uint64_t scene = uint_or(doc_, "scene", 0, name_ + ": scene");
            const json& s = array_element(doc_, "scenes", scene, name_ + ": scene");
            if (auto it = s.find("nodes"); it != s.end()) {
                if (!it->is_array()) fail(name_ + ": scenes[" + std::to_string(scene) + "].nodes is not an array");
                for (size_t k = 0; k < it->size(); ++k)
                    roots.push_back(as_uint((*it)[k], name_ + ": scenes[" + std::to_string(scene) + "].nodes[" +
                                                          std::to_string(k) + "]"));
            }
        } else {
            std::vector<bool> child(node_count, false);
            for (size_t n = 0; n < node_count; ++n)
                for (uint64_t c : children(n))
                    if (c < node_count) child[c] = true;
            for (size_t n = 0; n < node_count; ++n)
                if (!child[n]) roots.push_back(n);
        }
        std::vector<uint8_t> on_path(node_count, 0);
        for (uint64_t r : roots) visit(r, kIdentity, on_path, 0);
    }

private:
    // A required extension this loader can honour: the geometry ones it implements, and those
    // that only affect materials, textures or lights (which it ignores). Anything else (e.g.
    // EXT_meshopt_compression, EXT_mesh_gpu_instancing) could change the geometry: refused.
    static bool geometry_safe_extension(const std::string& e) {
        static const char* const kSafe[] = {"KHR_draco_mesh_compression", "KHR_mesh_quantization",
                                            "KHR_texture_transform",      "KHR_texture_basisu",
                                            "EXT_texture_webp",           "EXT_texture_avif",
                                            "KHR_lights_punctual",        "KHR_materials_unlit"};
        for (const char* safe : kSafe)
            if (e == safe) return true;
        return e.rfind("KHR_materials_", 0) == 0;
    }

    size_t array_size(const char* key) {
        auto it = doc_.find(key);
        if (it == doc_.end()) return 0;
        if (!it->is_array()) fail(name_ + ": " + key + " is not an array");
        return it->size();
    }

    std::vector<uint64_t> children(uint64_t node) {
        const json& n = array_element(doc_, "nodes", node, name_ + ": a node");
        std::vector<uint64_t> out;
        if (auto it = n.find("children"); it != n.end()) {
            const std::string where = name_ + ": nodes[" + std::to_string(node) + "].children";
            if (!it->is_array()) fail(where + " is not an array");
            for (size_t k = 0; k < it->size(); ++k) out.push_back(as_uint((*it)[k], where + "[" + std::to_string(k) + "]"));
        }
        return out;
    }

    std::vector<double> numbers(const json& n, const char* key, size_t count, const std::string& where) {
        const json& a = n[key];
        if (!a.is_array() || a.size() != count)
            fail(where + "." + key + " must be an array of " + std::to_string(count) + " numbers");
        std::vector<double> out;
        for (const json& x : a) {
            if (!x.is_number() || !std::isfinite(x.get<double>())) fail(where + "." + key + " has a non-finite entry");
            out.push_back(x.get<double>());
        }
        return out;
    }

    Mat4 local_transform(const json& n, const std::string& where) {
        if (n.contains("matrix")) {
            const std::vector<double> m = numbers(n, "matrix", 16, where);
            Mat4 out{};
            std::copy(m.begin(), m.end(), out.begin());
            return out;
        }
        std::vector<double> t = {0, 0, 0}, r = {0, 0, 0, 1}, s = {1, 1, 1};
        if (n.contains("translation")) t = numbers(n, "translation", 3, where);
        if (n.contains("rotation")) r = numbers(n, "rotation", 4, where);
        if (n.contains("scale")) s = numbers(n, "scale", 3, where);
        const double len = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
        if (!(len > 0)) fail(where + ".rotation is a zero quaternion");
        const double x = r[0] / len, y = r[1] / len, z = r[2] / len, w = r[3] / len;
        const double rot[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w),   // column 0
                               2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w),   // column 1
                               2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)};  // column 2
        Mat4 out = kIdentity;
        for (int c = 0; c < 3; ++c)
            for (int row = 0; row < 3; ++row) out[c * 4 + row] = rot[c * 3 + row] * s[c];
        for (int row = 0; row < 3; ++row) out[12 + row] = t[row];
        return out;
    }

    void visit(uint64_t node, const Mat4& parent, std::vector<uint8_t>& on_path, int depth) {
        const std::string where = name_ + ": nodes[" + std::to_string(node) + "]";
        const json& n = array_element(doc_, "nodes", node, name_ + ": a scene or node");
        if (on_path[node]) fail(where + " is its own ancestor (a cycle in the node hierarchy)");
        if (depth > 1024) fail(where + " is nested more than 1024 levels deep");
        const Mat4 world = multiply(parent, local_transform(n, where));
        if (n.contains("mesh")) load_mesh(as_uint(n["mesh"], where + ".mesh"), world);
        on_path[node] = 1;
        for (uint64_t c : children(node)) visit(c, world, on_path, depth + 1);
        on_path[node] = 0;
    }

    const std::vector<uint8_t>& buffer(uint64_t index, const std::string& where) {
        const json& b = array_element(doc_, "buffers", index, where);
        if (loaded_[index]) return buffers_[index];
        const std::string self = name_ + ": buffers[" + std::to_string(index) + "]";
        const uint64_t length = as_uint(member(b, "byteLength", self), self + ".byteLength");
        std::vector<uint8_t> data;
        if (auto it = b.find("uri"); it != b.end()) {
            if (!it->is_string()) fail(self + ".uri is not a string");
            const std::string uri = it->get<std::string>();
            if (uri.rfind("data:", 0) == 0) {
                const size_t comma = uri.find(',');
                if (comma == std::string::npos || comma < 12 || uri.compare(comma - 7, 7, ";base64") != 0)
                    fail(self + ": only base64 data: URIs are supported");
                data = base64_decode(uri, comma + 1, self);
            } else {
                if (uri.find("://") != std::string::npos || uri.rfind("file:", 0) == 0)
                    fail(self + ": URI scheme of \"" + uri + "\" is not supported (relative paths and data: only)");
                if (base_dir_.empty()) fail(self + ": external URI \"" + uri + "\" but no folder to resolve it in");
                const std::string path = base_dir_ + "/" + percent_decode(uri, self);
                std::string error;
                if (!read_file(path, &data, &error)) fail(self + ": " + error);
            }
        } else {
            if (index != 0 || !has_bin_) fail(self + " has no uri and is not the GLB binary chunk");
            data = bin_;
        }
        if (data.size() < length)
            fail(self + " holds " + std::to_string(data.size()) + " bytes, fewer than its byteLength " +
                 std::to_string(length));
        data.resize(size_t(length));
        buffers_[index] = std::move(data);
        loaded_[index] = true;
        return buffers_[index];
    }

    struct View {
        const uint8_t* data;
        uint64_t size, stride;  // stride 0 = tightly packed
    };

    View buffer_view(uint64_t index, const std::string& where) {
        const json& v = array_element(doc_, "bufferViews", index, where);
        const std::string self = name_ + ": bufferViews[" + std::to_string(index) + "]";
        const std::vector<uint8_t>& b = buffer(as_uint(member(v, "buffer", self), self + ".buffer"), self);
        const uint64_t offset = uint_or(v, "byteOffset", 0, self);
        const uint64_t length = as_uint(member(v, "byteLength", self), self + ".byteLength");
        if (offset > b.size() || length > b.size() - offset)
            fail(self + " (offset " + std::to_string(offset) + ", length " + std::to_string(length) +
                 ") runs past the end of its " + std::to_string(b.size()) + "-byte buffer");
        const uint64_t stride = uint_or(v, "byteStride", 0, self);
        if (stride != 0 && (stride < 4 || stride > 252)) fail(self + ".byteStride must be in 4..252");
        return {b.data() + offset, length, stride};
    }

    // Reads accessor `index` as `components` values per element, converted to double (applying
    // the normalisation of normalised integer types). `types` lists the accepted glTF types.
    std::vector<double> accessor(uint64_t index, std::initializer_list<const char*> types, bool integer_only,
                                 const std::string& where, uint32_t* components_out) {
        const json& a = array_element(doc_, "accessors", index, where);
        const std::string self = name_ + ": accessors[" + std::to_string(index) + "]";
        if (a.contains("sparse")) fail(self + " is sparse, which is not supported");
        const json& type_json = member(a, "type", self);
        const std::string type = type_json.is_string() ? type_json.get<std::string>() : "";
        uint32_t components = 0;
        for (const char* t : types)
            if (type == t)
                components = type == "SCALAR" ? 1 : type == "VEC2" ? 2 : type == "VEC3" ? 3 : type == "VEC4" ? 4 : 0;
        if (components == 0) fail(self + ".type \"" + type + "\" is not valid for " + where);
        const uint64_t component_type = as_uint(member(a, "componentType", self), self + ".componentType");
        uint32_t size = 0;
        switch (component_type) {
            case 5120: case 5121: size = 1; break;
            case 5122: case 5123: size = 2; break;
            case 5125: case 5126: size = 4; break;
            default: fail(self + ".componentType " + std::to_string(component_type) + " is not valid");
        }
        if (integer_only && (component_type != 5121 && component_type != 5123 && component_type != 5125))
            fail(self + ".componentType must be an unsigned integer type for " + where);
        const bool normalized = a.value("normalized", false);
        const uint64_t count = as_uint(member(a, "count", self), self + ".count");
        if (count == 0 || count > kMaxElements) fail(self + ".count must be in 1..2^31");
        const uint64_t offset = uint_or(a, "byteOffset", 0, self);
        if (offset % size != 0) fail(self + ".byteOffset is not a multiple of its component size");
        const uint64_t element = uint64_t(components) * size;
        *components_out = components;
        if (!a.contains("bufferView")) {  // all zeros, per the specification
            if (count > (uint64_t(1) << 24)) fail(self + " has no bufferView and more than 2^24 elements");
            return std::vector<double>(size_t(count * components), 0.0);
        }
        const View view = buffer_view(as_uint(a["bufferView"], self + ".bufferView"), self);
        const uint64_t stride = view.stride ? view.stride : element;
        if (stride < element) fail(self + ": the buffer view's byteStride is smaller than one element");
        // offset + stride (count - 1) + element <= view.size; count < 2^31 and stride < 2^8 cannot overflow.
        if (offset > view.size || stride * (count - 1) + element > view.size - offset)
            fail(self + " (" + std::to_string(count) + " elements from offset " + std::to_string(offset) +
                 ") runs past the end of its " + std::to_string(view.size) + "-byte buffer view");
        std::vector<double> out(size_t(count * components), 0.0);
        for (uint64_t e = 0; e < count; ++e) {
            const uint8_t* p = view.data + offset + e * stride;
            for (uint32_t c = 0; c < components; ++c, p += size) {
                double x = 0;
                switch (component_type) {
                    case 5120: { int8_t v; std::memcpy(&v, p, 1); x = normalized ? std::max(v / 127.0, -1.0) : v; break; }
                    case 5121: { uint8_t v; std::memcpy(&v, p, 1); x = normalized ? v / 255.0 : v; break; }
                    case 5122: { int16_t v; std::memcpy(&v, p, 2); x = normalized ? std::max(v / 32767.0, -1.0) : v; break; }
                    case 5123: { uint16_t v; std::memcpy(&v, p, 2); x = normalized ? v / 65535.0 : v; break; }
                    case 5125: { uint32_t v; std::memcpy(&v, p, 4); x = v; break; }
                    default: { float v; std::memcpy(&v, p, 4); x = v; break; }
                }
                out[size_t(e * components + c)] = x;
            }
        }
        return out;
    }

    std::vector<float> vec3_attribute(uint64_t index, std::initializer_list<const char*> types, const std::string& where) {
        uint32_t components = 0;
        const std::vector<double> raw = accessor(index, types, false, where, &components);
        const size_t count = raw.size() / components;
        std::vector<float> out(count * 3, 0.0f);
        for (size_t e = 0; e < count; ++e)
            for (uint32_t c = 0; c < 3 && c < components; ++c) out[e * 3 + c] = float(raw[e * components + c]);
        return out;
    }

    void load_mesh(uint64_t index, const Mat4& transform) {
        const json& m = array_element(doc_, "meshes", index, name_ + ": a node");
        const std::string self = name_ + ": meshes[" + std::to_string(index) + "]";
        const json& primitives = member(m, "primitives", self);
        if (!primitives.is_array()) fail(self + ".primitives is not an array");
        for (size_t k = 0; k < primitives.size(); ++k) {
            const std::string where = self + ".primitives[" + std::to_string(k) + "]";
            const json& p = primitives[k];
            if (!p.is_object()) fail(where + " is not an object");
            const uint64_t mode = uint_or(p, "mode", 4, where);
            if (mode > 6) fail(where + ".mode " + std::to_string(mode) + " is not valid");
            if (mode < 4) continue;  // points and lines
            const json& attributes = member(p, "attributes", where);
            if (!attributes.is_object()) fail(where + ".attributes is not an object");
            Primitive prim;
            bool draco = false;
            if (auto ext = p.find("extensions"); ext != p.end() && ext->is_object() &&
                                                 ext->contains("KHR_draco_mesh_compression")) {
                draco = true;
                load_draco_primitive((*ext)["KHR_draco_mesh_compression"], where, &prim);
            } else {
                if (!attributes.contains("POSITION")) fail(where + ".attributes.POSITION is missing");
                prim.positions = vec3_attribute(as_uint(attributes["POSITION"], where + ".attributes.POSITION"),
                                                {"VEC3"}, where + " POSITION");
                if (attributes.contains("NORMAL"))
                    prim.normals = vec3_attribute(as_uint(attributes["NORMAL"], where + ".attributes.NORMAL"),
                                                  {"VEC3"}, where + " NORMAL");
                if (attributes.contains("COLOR_0"))
                    prim.colors = vec3_attribute(as_uint(attributes["COLOR_0"], where + ".attributes.COLOR_0"),
                                                 {"VEC3", "VEC4"}, where + " COLOR_0");
                const size_t count = prim.positions.size() / 3;
                if (prim.normals.size() != prim.positions.size() && !prim.normals.empty())
                    fail(where + ": NORMAL and POSITION have different counts");
                if (prim.colors.size() != prim.positions.size() && !prim.colors.empty())
                    fail(where + ": COLOR_0 and POSITION have different counts");
                std::vector<uint32_t> corners;
                if (p.contains("indices")) {
                    uint32_t components = 0;
                    const std::vector<double> raw =
                        accessor(as_uint(p["indices"], where + ".indices"), {"SCALAR"}, true, where + " indices", &components);
                    corners.reserve(raw.size());
                    for (double x : raw) {
                        if (x >= double(count))
                            fail(where + ": index " + std::to_string(uint64_t(x)) + " is out of range (" +
                                 std::to_string(count) + " vertices)");
                        corners.push_back(uint32_t(x));
                    }
                } else {
                    corners.resize(count);
                    for (size_t v = 0; v < count; ++v) corners[v] = uint32_t(v);
                }
                prim.indices = triangulate(corners, mode);
            }
            builder_->add(prim, transform, where);
            if (draco) builder_->count_draco();
        }
    }

    static std::vector<uint32_t> triangulate(const std::vector<uint32_t>& c, uint64_t mode) {
        std::vector<uint32_t> out;
        if (mode == 4) {
            out.assign(c.begin(), c.begin() + (c.size() / 3) * 3);
        } else if (mode == 5) {  // strip: every other triangle reversed to keep the winding
            for (size_t i = 2; i < c.size(); ++i) {
                if (i % 2 == 0) out.insert(out.end(), {c[i - 2], c[i - 1], c[i]});
                else out.insert(out.end(), {c[i - 1], c[i - 2], c[i]});
            }
        } else {  // fan
            for (size_t i = 2; i < c.size(); ++i) out.insert(out.end(), {c[0], c[i - 1], c[i]});
        }
        return out;
    }

    void load_draco_primitive(const json& ext, const std::string& where, Primitive* prim) {
        const std::string self = where + ".extensions.KHR_draco_mesh_compression";
        if (!ext.is_object()) fail(self + " is not an object");
        const View view = buffer_view(as_uint(member(ext, "bufferView", self), self + ".bufferView"), self);
        const json& attributes = member(ext, "attributes", self);
        if (!attributes.is_object()) fail(self + ".attributes is not an object");
        std::unique_ptr<draco::Mesh> mesh = decode_draco(view.data, size_t(view.size), self);
        auto get = [&](const char* semantic, std::vector<float>* out) {
            auto it = attributes.find(semantic);
            if (it == attributes.end()) return false;
            const uint64_t id = as_uint(*it, self + ".attributes." + semantic);
            const draco::PointAttribute* att =
                id > std::numeric_limits<uint32_t>::max() ? nullptr : mesh->GetAttributeByUniqueId(uint32_t(id));
            if (!att) fail(self + ".attributes." + semantic + ": the Draco data has no attribute " + std::to_string(id));
            return draco_attribute(*mesh, att, semantic, self, out);
        };
        if (!get("POSITION", &prim->positions)) fail(self + ".attributes.POSITION is missing");
        get("NORMAL", &prim->normals);
        get("COLOR_0", &prim->colors);
        draco_faces(*mesh, prim);
    }

    std::string name_, base_dir_;
    MeshBuilder* builder_;
    json doc_;
    std::vector<uint8_t> bin_;
    bool has_bin_ = false;
    std::vector<std::vector<uint8_t>> buffers_;
    std::vector<bool> loaded_;
};

uint32_t read_u32(const uint8_t* p) {
    uint32_t v;
    std::memcpy(&v, p, 4);
    return v;  // little-endian hosts only (x86-64, AArch64)
}

void load_glb(const uint8_t* data, size_t size, const std::string& name, const std::string& base_dir,
              MeshBuilder* builder) {
    if (size < 20) fail(name + ": too short for a GLB header");
    if (read_u32(data) != 0x46546C67u) fail(name + ": not a GLB file (bad magic)");
    if (read_u32(data + 4) != 2) fail(name + ": GLB version " + std::to_string(read_u32(data + 4)) + " is not 2");
    const uint64_t length = read_u32(data + 8);
    if (length > size) fail(name + ": the GLB header claims " + std::to_string(length) + " bytes, the file has " +
                            std::to_string(size));
    uint64_t at = 12;
    const uint8_t* json_chunk = nullptr;
    uint64_t json_size = 0;
    const uint8_t* bin = nullptr;
    uint64_t bin_size = 0;
    bool has_bin = false;
    for (int chunk = 0; at < length; ++chunk) {
        if (length - at < 8) fail(name + ": truncated GLB chunk header at offset " + std::to_string(at));
        const uint64_t chunk_size = read_u32(data + at), type = read_u32(data + at + 4);
        at += 8;
        if (chunk_size > length - at)
            fail(name + ": GLB chunk " + std::to_string(chunk) + " runs past the end of the file");
        if (chunk == 0) {
            if (type != 0x4E4F534Au) fail(name + ": the first GLB chunk is not JSON");
            json_chunk = data + at, json_size = chunk_size;
        } else if (chunk == 1 && type == 0x004E4942u) {
            bin = data + at, bin_size = chunk_size, has_bin = true;
        }
        at += chunk_size;
    }
    if (!json_chunk) fail(name + ": the GLB file has no JSON chunk");
    Gltf gltf(name, base_dir, builder);
    gltf.load(reinterpret_cast<const char*>(json_chunk), size_t(json_size), bin, size_t(bin_size), has_bin);
}

// ---- Wavefront OBJ ---------------------------------------------------------------------------

struct PairHash {
    size_t operator()(const std::pair<uint32_t, uint32_t>& p) const {
        return std::hash<uint64_t>()((uint64_t(p.first) << 32) | p.second);
    }
};

void load_obj(const uint8_t* data, size_t size, const std::string& name, MeshBuilder* builder) {
    std::vector<float> v, vc, vn;  // positions, their colours (or empty), normals
    bool colors = false;
    constexpr uint32_t kNone = 0xFFFFFFFFu;
    std::unordered_map<std::pair<uint32_t, uint32_t>, uint32_t, PairHash> unified;
    std::vector<std::pair<uint32_t, uint32_t>> corners_of_vertex;  // per output vertex: (v, vn)
    std::vector<uint32_t> indices, face;
    const char* p = reinterpret_cast<const char*>(data);
    const char* end = p + size;
    uint64_t line_number = 0;
    auto where = [&] { return name + ":" + std::to_string(line_number); };
    auto parse_float = [&](const char*& s, const char* line_end, float* out) {
        while (s < line_end && (*s == ' ' || *s == '\t')) ++s;
        if (s == line_end) return false;
        char buffer[64];
        size_t n = 0;
        while (s + n < line_end && s[n] != ' ' && s[n] != '\t') {
            if (n == sizeof(buffer) - 1) fail(where() + ": a number is too long");
            buffer[n] = s[n], ++n;
        }
        buffer[n] = 0;
        char* stop = nullptr;
        const double x = std::strtod(buffer, &stop);
        if (stop != buffer + n) fail(where() + ": \"" + std::string(buffer) + "\" is not a number");
        *out = float(x);
        s += n;
        return true;
    };
    auto resolve = [&](long long index, size_t count, const char* what) -> uint32_t {
        long long resolved = index > 0 ? index - 1 : index < 0 ? (long long)count + index : -1;
        if (index == 0 || resolved < 0 || resolved >= (long long)count)
            fail(where() + ": " + what + " index " + std::to_string(index) + " is out of range (" +
                 std::to_string(count) + " defined so far)");
        return uint32_t(resolved);
    };
    while (p < end) {
        const char* line_end = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
        if (!line_end) line_end = end;
        ++line_number;
        const char* s = p;
        p = line_end < end ? line_end + 1 : end;
        const char* stop = line_end;
        if (const void* hash = std::memchr(s, '#', size_t(stop - s))) stop = static_cast<const char*>(hash);
        while (stop > s && (stop[-1] == '\r' || stop[-1] == ' ' || stop[-1] == '\t')) --stop;
        while (s < stop && (*s == ' ' || *s == '\t')) ++s;
        if (stop - s < 2) continue;
        if (s[0] == 'v' && (s[1] == ' ' || s[1] == '\t')) {
            s += 1;
            float x[6];
            int n = 0;
            while (n < 6 && parse_float(s, stop, &x[n])) ++n;
            if (n != 3 && n != 4 && n != 6) fail(where() + ": a vertex needs 3 coordinates (or 3 and an RGB colour)");
            if (s != stop) fail(where() + ": unexpected data after the vertex");
            if (v.size() / 3 >= kMaxElements) fail(where() + ": more than 2^31 vertices");
            v.insert(v.end(), x, x + 3);
            if (n == 6 && !colors) {
                colors = true;
                vc.assign(v.size() - 3, 1.0f);
            }
            if (colors) {
                if (n == 6) vc.insert(vc.end(), x + 3, x + 6);
                else vc.insert(vc.end(), {1.0f, 1.0f, 1.0f});
            }
        } else if (s[0] == 'v' && s[1] == 'n' && (stop - s > 2 && (s[2] == ' ' || s[2] == '\t'))) {
            s += 2;
            float x[3];
            for (float& c : x)
                if (!parse_float(s, stop, &c)) fail(where() + ": a normal needs 3 coordinates");
            if (s != stop) fail(where() + ": unexpected data after the normal");
            if (vn.size() / 3 >= kMaxElements) fail(where() + ": more than 2^31 normals");
            vn.insert(vn.end(), x, x + 3);
        } else if (s[0] == 'f' && (s[1] == ' ' || s[1] == '\t')) {
            s += 1;
            face.clear();
            while (true) {
                while (s < stop && (*s == ' ' || *s == '\t')) ++s;
                if (s == stop) break;
                // v, v/vt, v//vn or v/vt/vn
                long long parts[3] = {0, 0, 0};
                bool present[3] = {false, false, false};
                for (int part = 0; part < 3; ++part) {
                    const char* begin = s;
                    if (s < stop && (*s == '-' || *s == '+')) ++s;
                    const char* digits = s;
                    while (s < stop && *s >= '0' && *s <= '9') ++s;
                    if (digits > begin && s == digits) fail(where() + ": a sign without digits in a face corner");
                    if (s > digits) {
                        if (s - begin > 12) fail(where() + ": face index too long");
                        parts[part] = std::stoll(std::string(begin, s));
                        present[part] = true;
                    }
                    if (s < stop && *s == '/' && part < 2) {
                        ++s;
                        continue;
                    }
                    break;
                }
                if (s < stop && *s != ' ' && *s != '\t') fail(where() + ": malformed face corner");
                if (!present[0]) fail(where() + ": a face corner has no vertex index");
                const uint32_t vi = resolve(parts[0], v.size() / 3, "vertex");
                const uint32_t ni = present[2] ? resolve(parts[2], vn.size() / 3, "normal") : kNone;
                auto [it, inserted] = unified.try_emplace({vi, ni}, uint32_t(corners_of_vertex.size()));
                if (inserted) corners_of_vertex.push_back({vi, ni});
                face.push_back(it->second);
            }
            if (face.size() < 3) fail(where() + ": a face needs at least 3 corners");
            for (size_t k = 2; k < face.size(); ++k) {
                if (indices.size() + 3 > kMaxElements) fail(where() + ": more than 2^31 triangle corners");
                indices.insert(indices.end(), {face[0], face[k - 1], face[k]});
            }
        }
    }
    Primitive prim;
    const size_t count = corners_of_vertex.size();
    prim.positions.resize(count * 3);
    bool any_normal = false;
    for (const auto& c : corners_of_vertex) any_normal |= c.second != kNone;
    if (any_normal) prim.normals.assign(count * 3, 0.0f);  // zero = computed later
    if (colors) prim.colors.resize(count * 3);
    for (size_t i = 0; i < count; ++i) {
        const auto [vi, ni] = corners_of_vertex[i];
        std::copy(&v[size_t(vi) * 3], &v[size_t(vi) * 3] + 3, &prim.positions[i * 3]);
        if (ni != kNone) std::copy(&vn[size_t(ni) * 3], &vn[size_t(ni) * 3] + 3, &prim.normals[i * 3]);
        if (colors) std::copy(&vc[size_t(vi) * 3], &vc[size_t(vi) * 3] + 3, &prim.colors[i * 3]);
    }
    prim.indices = std::move(indices);
    builder->add(prim, kIdentity, name);
}

std::string lower_extension(const std::string& path) {
    const size_t dot = path.find_last_of('.');
    const size_t slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string ext = path.substr(dot + 1);
    for (char& c : ext) c = char(std::tolower(uint8_t(c)));
    return ext;
}

}  // namespace

bool mesh_format_from_path(const std::string& path, MeshFormat* format) {
    const std::string ext = lower_extension(path);
    if (ext == "gltf") return *format = MeshFormat::Gltf, true;
    if (ext == "glb") return *format = MeshFormat::Glb, true;
    if (ext == "drc") return *format = MeshFormat::Draco, true;
    if (ext == "obj") return *format = MeshFormat::Obj, true;
    return false;
}

bool load_mesh_from_memory(const void* data, size_t size, MeshFormat format, const std::string& base_dir,
                           const std::string& name, Mesh* mesh, std::string* error) {
    if (!mesh || !error) return false;
    if (!data && size > 0) return *error = name + ": no data", false;
    static const uint8_t kEmpty = 0;
    const uint8_t* bytes = data ? static_cast<const uint8_t*>(data) : &kEmpty;
    try {
        MeshBuilder builder;
        switch (format) {
            case MeshFormat::Gltf: {
                Gltf gltf(name, base_dir, &builder);
                gltf.load(reinterpret_cast<const char*>(bytes), size, nullptr, 0, false);
                break;
            }
            case MeshFormat::Glb: load_glb(bytes, size, name, base_dir, &builder); break;
            case MeshFormat::Draco: load_drc(bytes, size, name, &builder); break;
            case MeshFormat::Obj: load_obj(bytes, size, name, &builder); break;
            default: fail(name + ": unknown mesh format");
        }
        builder.finish(name, mesh);
        return true;
    } catch (const LoadError& e) {
        *error = e.what();
    } catch (const std::bad_alloc&) {
        *error = name + ": out of memory";
    } catch (const std::exception& e) {
        *error = name + ": " + e.what();
    }
    return false;
}

bool load_mesh(const std::string& path, Mesh* mesh, std::string* error) {
    if (!mesh || !error) return false;
    MeshFormat format;
    if (!mesh_format_from_path(path, &format))
        return *error = path + ": unknown mesh format (expected .gltf, .glb, .drc or .obj)", false;
    std::vector<uint8_t> bytes;
    if (!read_file(path, &bytes, error)) return false;
    const size_t slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash == 0 ? 1 : slash);
    return load_mesh_from_memory(bytes.data(), bytes.size(), format, dir, path, mesh, error);
}

bool write_obj(const std::string& path, const Mesh& mesh, std::string* error) {
    std::FILE* file = std::fopen(path.c_str(), "wb");
    if (!file) return *error = "cannot create " + path + ": " + std::strerror(errno), false;
    const uint32_t n = mesh.vertex_count();
    const bool colors = mesh.albedos.size() == mesh.positions.size();
    const bool normals = mesh.normals.size() == mesh.positions.size();
    for (uint32_t v = 0; v < n; ++v) {
        const float* p = &mesh.positions[size_t(v) * 3];
        if (colors) {
            const float* c = &mesh.albedos[size_t(v) * 3];
            std::fprintf(file, "v %.9g %.9g %.9g %.9g %.9g %.9g\n", p[0], p[1], p[2], c[0], c[1], c[2]);
        } else {
            std::fprintf(file, "v %.9g %.9g %.9g\n", p[0], p[1], p[2]);
        }
    }
    if (normals)
        for (uint32_t v = 0; v < n; ++v) {
            const float* q = &mesh.normals[size_t(v) * 3];
            std::fprintf(file, "vn %.9g %.9g %.9g\n", q[0], q[1], q[2]);
        }
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t a = mesh.indices[t] + 1, b = mesh.indices[t + 1] + 1, c = mesh.indices[t + 2] + 1;
        if (normals) std::fprintf(file, "f %u//%u %u//%u %u//%u\n", a, a, b, b, c, c);
        else std::fprintf(file, "f %u %u %u\n", a, b, c);
    }
    const bool ok = std::ferror(file) == 0;
    if (std::fclose(file) != 0 || !ok) return *error = "cannot write " + path, false;
    return true;
}

}  // namespace opal::tools
