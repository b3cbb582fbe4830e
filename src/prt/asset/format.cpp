// The .opalprt container (opal_prt.h, "THE FILE FORMAT"): header, CRC-checked blocks, the Draco
// streams of the mesh and the transfer, raw CPCA and probe blocks. Decoding checks every count
// against the bytes present before it allocates.
#include "prt/asset/asset.h"

#include <draco/compression/config/compression_shared.h>
#include <draco/compression/decode.h>
#include <draco/attributes/attribute_quantization_transform.h>
#include <draco/compression/expert_encode.h>
#include <draco/mesh/mesh.h>
#include <draco/point_cloud/point_cloud.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

namespace opal::prt::asset {
namespace {

constexpr uint8_t kMagic[8] = {'O', 'P', 'A', 'L', 'P', 'R', 'T', 0};
constexpr uint32_t kHeaderSize = kFileHeaderSize;
constexpr uint32_t kBlockHeaderSize = 24;

constexpr uint32_t fourcc(char a, char b, char c, char d) {
    return uint32_t(uint8_t(a)) | uint32_t(uint8_t(b)) << 8 | uint32_t(uint8_t(c)) << 16 | uint32_t(uint8_t(d)) << 24;
}
constexpr uint32_t kBlockMesh = fourcc('M', 'E', 'S', 'H');
constexpr uint32_t kBlockTransfer = fourcc('X', 'F', 'E', 'R');
constexpr uint32_t kBlockCpca = fourcc('C', 'P', 'C', 'A');
constexpr uint32_t kBlockProbes = fourcc('P', 'R', 'O', 'B');

// ---- little-endian byte writing and reading --------------------------------------------------

struct Writer {
    std::vector<uint8_t>* out;
    void u8(uint8_t v) { out->push_back(v); }
    void u32(uint32_t v) {
        for (int b = 0; b < 4; ++b) out->push_back(uint8_t(v >> (8 * b)));
    }
    void u64(uint64_t v) {
        for (int b = 0; b < 8; ++b) out->push_back(uint8_t(v >> (8 * b)));
    }
    void f32(float v) {
        uint32_t bits;
        std::memcpy(&bits, &v, 4);
        u32(bits);
    }
    void bytes(const void* data, size_t size) {
        const uint8_t* p = static_cast<const uint8_t*>(data);
        out->insert(out->end(), p, p + size);
    }
};

uint32_t get_u32(const uint8_t* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
uint64_t get_u64(const uint8_t* p) { return uint64_t(get_u32(p)) | uint64_t(get_u32(p + 4)) << 32; }
float get_f32(const uint8_t* p) {
    const uint32_t bits = get_u32(p);
    float v;
    std::memcpy(&v, &bits, 4);
    return v;
}

// A bounds-checked cursor over a payload.
struct Reader {
    const uint8_t* p;
    size_t left;
    bool take(size_t n, const uint8_t** at) {
        if (n > left) return false;
        *at = p;
        p += n;
        left -= n;
        return true;
    }
    bool u32(uint32_t* v) {
        const uint8_t* at;
        if (!take(4, &at)) return false;
        *v = get_u32(at);
        return true;
    }
};

// ---- lossless float <-> order-preserving integer --------------------------------------------

// Maps a float's bits to an int32 that sorts like the float (negative values flipped), so that
// Draco's difference prediction sees small steps between nearby values. A bijection.
int32_t float_key(float value) {
    uint32_t bits;
    std::memcpy(&bits, &value, 4);
    const uint32_t key = (bits & 0x80000000u) ? (bits ^ 0x7FFFFFFFu) : bits;
    int32_t out;
    std::memcpy(&out, &key, 4);
    return out;
}
float key_float(int32_t key_signed) {
    uint32_t key;
    std::memcpy(&key, &key_signed, 4);
    const uint32_t bits = (key & 0x80000000u) ? (key ^ 0x7FFFFFFFu) : key;
    float out;
    std::memcpy(&out, &bits, 4);
    return out;
}

// ---- Draco streams ---------------------------------------------------------------------------

// Adds the Draco attribute(s) of one value kind, `components` floats per point given by
// value(point, k). Quantised (bits 4..30): one float32 attribute Draco quantises. Lossless
// (bits 0): each float's order-preserving key split into two int32 attributes, the high 16 bits
// (sign, exponent and top mantissa bits, which change slowly from vertex to vertex and so
// predict well) and the low 16 bits; Draco's integer coder sizes its symbol tables by the
// largest value, so 16-bit halves keep it fast. `bits` receives the quantisation of each added
// attribute (0 for the lossless halves).
template <typename Value>
void add_values(draco::PointCloud* cloud, draco::GeometryAttribute::Type type, int components, uint32_t points,
                uint32_t quantisation, std::vector<uint32_t>* bits, Value&& value) {
    const int halves = quantisation == 0 ? 2 : 1;
    for (int half = 0; half < halves; ++half) {
        draco::GeometryAttribute attribute;
        attribute.Init(half == 0 ? type : draco::GeometryAttribute::GENERIC, nullptr, uint8_t(components),
                       quantisation == 0 ? draco::DT_INT32 : draco::DT_FLOAT32, false, 4 * components, 0);
        const int id = cloud->AddAttribute(attribute, true, points);
        draco::PointAttribute* pa = cloud->attribute(id);
        std::vector<uint8_t> element(4 * size_t(components));
        for (uint32_t v = 0; v < points; ++v) {
            for (int k = 0; k < components; ++k) {
                const float x = value(v, k);
                if (quantisation == 0) {
                    const int32_t key = float_key(x);
                    const int32_t part = half == 0 ? (key >> 16) : (key & 0xFFFF);
                    std::memcpy(&element[4 * k], &part, 4);
                } else {
                    std::memcpy(&element[4 * k], &x, 4);
                }
            }
            pa->SetAttributeValue(draco::AttributeValueIndex(v), element.data());
        }
        bits->push_back(quantisation);
    }
}

// Draco's sequential mesh decoder refuses more points than three per face, so a mesh with
// vertices no triangle references (vertex_count > 3 triangle_count) is stored with this many
// faces (0, 0, 0) after its triangles, enough to cover the points; the loader expects exactly
// them and drops them. For every other mesh it is 0, and the file is unchanged.
uint32_t padding_faces(uint32_t points, uint32_t triangles) {
    const uint64_t covered = 3 * uint64_t(triangles);
    return points > covered ? uint32_t((uint64_t(points) - covered + 2) / 3) : 0;
}

// The Draco header this library writes: "DRACO", major, minor, encoder type, method, flags.
constexpr size_t kDracoHeaderSize = 11;

// Checks the Draco stream's header and its point (and face) counts before Draco decodes it.
bool check_draco_prefix(const uint8_t* p, size_t size, bool mesh, uint32_t points, uint32_t faces,
                        const char* block, Message* m) {
    if (size < kDracoHeaderSize || std::memcmp(p, "DRACO", 5) != 0) {
        m->set("corrupt file: the %s block does not hold a Draco stream", block);
        return false;
    }
    const uint8_t major = mesh ? draco::kDracoMeshBitstreamVersionMajor : draco::kDracoPointCloudBitstreamVersionMajor;
    const uint8_t minor = mesh ? draco::kDracoMeshBitstreamVersionMinor : draco::kDracoPointCloudBitstreamVersionMinor;
    if (p[5] != major || p[6] != minor) {
        m->set("corrupt file: the %s block's Draco stream has bitstream version %u.%u; this loader reads %u.%u", block,
               p[5], p[6], major, minor);
        return false;
    }
    const uint8_t type = mesh ? draco::TRIANGULAR_MESH : draco::POINT_CLOUD;
    if (p[7] != type || p[8] != 0 || p[9] != 0 || p[10] != 0) {
        m->set("corrupt file: the %s block's Draco stream is not a sequential %s without metadata", block,
               mesh ? "mesh" : "point cloud");
        return false;
    }
    Reader r{p + kDracoHeaderSize, size - kDracoHeaderSize};
    if (mesh) {
        // num_faces, num_points: varints (bitstream 2.2).
        uint64_t counts[2] = {0, 0};
        for (uint64_t& count : counts) {
            int shift = 0;
            for (;;) {
                const uint8_t* at;
                if (!r.take(1, &at) || shift > 28) {
                    m->set("corrupt file: the %s block's Draco counts are cut off or malformed", block);
                    return false;
                }
                count |= uint64_t(*at & 0x7F) << shift;
                shift += 7;
                if (!(*at & 0x80)) break;
            }
        }
        if (counts[0] != faces || counts[1] != points) {
            m->set("corrupt file: the %s block's Draco stream has %llu faces and %llu points but the header says %u "
                   "triangles and %u vertices",
                   block, (unsigned long long)counts[0], (unsigned long long)counts[1], faces, points);
            return false;
        }
    } else {
        uint32_t count;
        if (!r.u32(&count)) {
            m->set("corrupt file: the %s block's Draco point count is cut off", block);
            return false;
        }
        if (count != points) {
            m->set("corrupt file: the %s block's Draco stream has %u points but the header says %u vertices", block,
                   count, points);
            return false;
        }
    }
    return true;
}

// The quantisation bits Draco stored for each attribute of a stream (0 for one it did not
// quantise), read by decoding once more with the transforms skipped (Draco keeps a quantised
// attribute's parameters only then). The block's own settings must agree with them.
bool stored_quantisation(const uint8_t* p, size_t size, bool mesh, const char* block, std::vector<uint32_t>* out,
                         Message* m) {
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(p), size);
    draco::Decoder decoder;
    decoder.SetSkipAttributeTransform(draco::GeometryAttribute::POSITION);
    decoder.SetSkipAttributeTransform(draco::GeometryAttribute::GENERIC);
    std::unique_ptr<draco::PointCloud> cloud;
    if (mesh) {
        auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
        if (decoded.ok()) cloud = std::move(decoded).value();
    } else {
        auto decoded = decoder.DecodePointCloudFromBuffer(&buffer);
        if (decoded.ok()) cloud = std::move(decoded).value();
    }
    if (!cloud) {
        m->set("corrupt file: the %s block's Draco stream does not decode without its transforms", block);
        return false;
    }
    out->assign(size_t(cloud->num_attributes()), 0u);
    for (int i = 0; i < cloud->num_attributes(); ++i) {
        draco::AttributeQuantizationTransform transform;
        const draco::PointAttribute& attribute = *cloud->attribute(i);
        if (attribute.GetAttributeTransformData() && transform.InitFromAttribute(attribute))
            (*out)[size_t(i)] = uint32_t(transform.quantization_bits());
    }
    return true;
}

// Checks that attributes [first, first + count) were stored with `bits` (0: losslessly, as two
// unquantised halves) as the block's settings say.
bool quantisation_matches(const std::vector<uint32_t>& stored, int first, int count, uint32_t bits, const char* block,
                          const char* name, Message* m) {
    for (int i = first; i < first + count; ++i)
        if (size_t(i) >= stored.size() || stored[size_t(i)] != bits) {
            m->set("corrupt file: the %s block says its %s use %u quantisation bits, but its Draco stream stores "
                   "attribute %d with %u",
                   block, name, bits, i, size_t(i) < stored.size() ? stored[size_t(i)] : 0u);
            return false;
        }
    return true;
}

// Checks one decoded Draco attribute and returns its element storage (stride 4 * components).
const uint8_t* attribute_data(const draco::PointCloud& cloud, int id, draco::GeometryAttribute::Type type,
                              int components, draco::DataType data_type, const char* block, const char* name,
                              Message* m, const draco::PointAttribute** out) {
    const draco::PointAttribute* pa = id < cloud.num_attributes() ? cloud.attribute(id) : nullptr;
    if (!pa || pa->attribute_type() != type || pa->num_components() != components || pa->data_type() != data_type ||
        pa->byte_stride() != 4 * components || pa->byte_offset() != 0 || !pa->buffer() ||
        pa->buffer()->data_size() < pa->size() * size_t(4) * components) {
        m->set("corrupt file: the %s block's Draco attribute %d (%s) is missing or has the wrong type or size", block,
               id, name);
        return nullptr;
    }
    for (uint32_t v = 0; v < cloud.num_points(); ++v)
        if (pa->mapped_index(draco::PointIndex(v)).value() >= pa->size()) {
            m->set("corrupt file: the %s block's Draco attribute %d (%s) maps point %u outside its values", block, id,
                   name, v);
            return nullptr;
        }
    *out = pa;
    return pa->buffer()->data();
}

// Reads the values add_values wrote, starting at attribute *id (advanced past them), into
// sink(point, k, x).
template <typename Sink>
bool read_values(const draco::PointCloud& cloud, int* id, draco::GeometryAttribute::Type type, int components,
                 uint32_t quantisation, const char* block, const char* name, Message* m, Sink&& sink) {
    const size_t stride = size_t(4) * components;
    if (quantisation != 0) {
        const draco::PointAttribute* pa = nullptr;
        const uint8_t* base = attribute_data(cloud, *id, type, components, draco::DT_FLOAT32, block, name, m, &pa);
        if (!base) return false;
        ++*id;
        for (uint32_t v = 0; v < cloud.num_points(); ++v) {
            const uint8_t* element = base + pa->mapped_index(draco::PointIndex(v)).value() * stride;
            for (int k = 0; k < components; ++k) {
                float x;
                std::memcpy(&x, element + 4 * k, 4);
                sink(v, k, x);
            }
        }
        return true;
    }
    const draco::PointAttribute *high = nullptr, *low = nullptr;
    const uint8_t* high_base = attribute_data(cloud, *id, type, components, draco::DT_INT32, block, name, m, &high);
    if (!high_base) return false;
    const uint8_t* low_base = attribute_data(cloud, *id + 1, draco::GeometryAttribute::GENERIC, components,
                                             draco::DT_INT32, block, name, m, &low);
    if (!low_base) return false;
    for (uint32_t v = 0; v < cloud.num_points(); ++v) {
        const uint8_t* h = high_base + high->mapped_index(draco::PointIndex(v)).value() * stride;
        const uint8_t* l = low_base + low->mapped_index(draco::PointIndex(v)).value() * stride;
        for (int k = 0; k < components; ++k) {
            int32_t hi, lo;
            std::memcpy(&hi, h + 4 * k, 4);
            std::memcpy(&lo, l + 4 * k, 4);
            if (hi < -32768 || hi > 32767 || lo < 0 || lo > 0xFFFF) {
                m->set("corrupt file: the %s block's lossless %s of point %u component %d is out of range", block,
                       name, v, k);
                return false;
            }
            sink(v, k, key_float(int32_t(uint32_t(hi) << 16 | uint32_t(lo))));
        }
    }
    *id += 2;
    return true;
}

bool encode_cloud(draco::PointCloud* cloud, draco::Mesh* mesh, std::vector<uint8_t>* out, Message* m,
                  const std::vector<uint32_t>& bits_per_attribute) {
    draco::ExpertEncoder encoder = mesh ? draco::ExpertEncoder(*mesh) : draco::ExpertEncoder(*cloud);
    encoder.SetEncodingMethod(mesh ? int(draco::MESH_SEQUENTIAL_ENCODING) : int(draco::POINT_CLOUD_SEQUENTIAL_ENCODING));
    const draco::PointCloud& geometry = mesh ? static_cast<const draco::PointCloud&>(*mesh) : *cloud;
    for (int a = 0; a < geometry.num_attributes(); ++a)
        if (bits_per_attribute[a] != 0) encoder.SetAttributeQuantization(a, int(bits_per_attribute[a]));
    draco::EncoderBuffer buffer;
    const draco::Status status = encoder.EncodeToBuffer(&buffer);
    if (!status.ok()) {
        m->set("Draco failed to encode the %s: %s", mesh ? "mesh" : "transfer", status.error_msg());
        return false;
    }
    out->insert(out->end(), reinterpret_cast<const uint8_t*>(buffer.data()),
                reinterpret_cast<const uint8_t*>(buffer.data()) + buffer.size());
    return true;
}

// Appends a block: header, then the payload `payload`.
void put_block(std::vector<uint8_t>* out, uint32_t type, const std::vector<uint8_t>& payload) {
    Writer w{out};
    w.u32(type);
    w.u32(0);
    w.u64(payload.size());
    w.u32(crc32(payload.data(), payload.size()));
    w.u32(0);
    w.bytes(payload.data(), payload.size());
}

bool expansion_ok(uint64_t decoded_bytes, uint64_t payload_bytes) {
    return decoded_bytes <= payload_bytes * uint64_t(OPAL_PRT_ASSET_MAX_EXPANSION);
}

// A Draco stream that compresses better than the loaders' expansion limit (nearly constant data
// over many points) gets zero bytes after it until the block is exactly large enough: at most
// 1/4096 of the decoded size. The Draco decoder stops at the end of its stream, so loaders read
// the padding as part of the block (CRC included) and ignore it. `prefix`: the block's settings
// before the stream, which the loaders do not count.
void pad_to_expansion_limit(uint64_t decoded_bytes, size_t prefix, std::vector<uint8_t>* payload) {
    const uint64_t limit = uint64_t(OPAL_PRT_ASSET_MAX_EXPANSION);
    const uint64_t need = prefix + (decoded_bytes + limit - 1) / limit;
    if (payload->size() < need) payload->resize(size_t(need), 0);
}

const char* block_name(uint32_t type) {
    switch (type) {
        case kBlockMesh: return "MESH";
        case kBlockTransfer: return "XFER";
        case kBlockCpca: return "CPCA";
        case kBlockProbes: return "PROB";
        default: return "unknown";
    }
}

}  // namespace

Status encode(const Data& d, const SaveOptions& options, std::vector<uint8_t>* out, Message* m) {
    const uint32_t n = d.vertex_count;
    const uint32_t n2 = d.order * d.order;
    std::vector<uint8_t> file;
    Writer w{&file};
    uint32_t block_count = 2 + (d.has_glossy ? 1 : 0) + uint32_t(d.grid_infos.size());
    w.bytes(kMagic, 8);
    w.u32(OPAL_PRT_ASSET_FORMAT_VERSION);
    w.u32(kHeaderSize);
    w.u32(d.order);
    w.u8(1);  // orthonormal
    w.u8(0);  // no Condon-Shortley phase
    w.u8(0);  // index l*l + l + m
    w.u8(0);  // channel-major
    w.u32(d.channels);
    w.u32(d.mode);
    w.u32(d.bounces);
    w.u32(d.flags);
    w.u32(d.sample_layout);
    w.u32(n);
    w.u32(d.triangle_count);
    w.u32(block_count);
    w.u32(0);
    w.u32(crc32(file.data(), file.size()));

    // MESH
    {
        std::vector<uint8_t> payload;
        Writer p{&payload};
        const uint32_t albedo_bits = d.has_albedo ? options.albedo_bits : 0;
        p.u32(options.position_bits);
        p.u32(options.normal_bits);
        p.u32(albedo_bits);
        p.u32(d.has_albedo ? 1 : 0);
        draco::Mesh mesh;
        mesh.set_num_points(n);
        std::vector<uint32_t> bits;
        add_values(&mesh, draco::GeometryAttribute::POSITION, 3, n, options.position_bits, &bits,
                   [&](uint32_t v, int k) { return d.positions[3 * size_t(v) + k]; });
        add_values(&mesh, draco::GeometryAttribute::GENERIC, 3, n, options.normal_bits, &bits,
                   [&](uint32_t v, int k) { return d.normals[3 * size_t(v) + k]; });
        if (d.has_albedo)
            add_values(&mesh, draco::GeometryAttribute::GENERIC, 3, n, albedo_bits, &bits,
                       [&](uint32_t v, int k) { return d.albedos[3 * size_t(v) + k]; });
        const uint32_t padding = padding_faces(n, d.triangle_count);
        mesh.SetNumFaces(d.triangle_count + padding);
        for (uint32_t t = 0; t < d.triangle_count; ++t) {
            draco::Mesh::Face face;
            for (int c = 0; c < 3; ++c) face[c] = draco::PointIndex(d.indices[3 * size_t(t) + c]);
            mesh.SetFace(draco::FaceIndex(t), face);
        }
        for (uint32_t t = 0; t < padding; ++t) {
            draco::Mesh::Face face;
            for (int c = 0; c < 3; ++c) face[c] = draco::PointIndex(0);
            mesh.SetFace(draco::FaceIndex(d.triangle_count + t), face);
        }
        if (!encode_cloud(nullptr, &mesh, &payload, m, bits)) return Status::EncoderFailed;
        const uint64_t decoded = uint64_t(n) * (d.has_albedo ? 36 : 24) + uint64_t(d.triangle_count) * 12;
        pad_to_expansion_limit(decoded, 16, &payload);  // four u32 settings
        put_block(&file, kBlockMesh, payload);
    }
    // XFER: one attribute per (channel, band).
    {
        std::vector<uint8_t> payload;
        Writer p{&payload};
        p.u32(options.transfer_bits);
        p.u32(0);
        draco::PointCloud cloud;
        cloud.set_num_points(n);
        std::vector<uint32_t> bits;
        for (uint32_t c = 0; c < d.channels; ++c)
            for (uint32_t l = 0; l < d.order; ++l)
                add_values(&cloud, draco::GeometryAttribute::GENERIC, int(2 * l + 1), n, options.transfer_bits, &bits,
                           [&](uint32_t v, int k) {
                               return d.transfer[(size_t(v) * d.channels + c) * n2 + l * l + uint32_t(k)];
                           });
        if (!encode_cloud(&cloud, nullptr, &payload, m, bits)) return Status::EncoderFailed;
        pad_to_expansion_limit(uint64_t(n) * d.channels * n2 * 4, 8, &payload);  // two u32 settings
        put_block(&file, kBlockTransfer, payload);
    }
    // CPCA
    if (d.has_glossy) {
        std::vector<uint8_t> payload;
        Writer p{&payload};
        p.u32(d.light_order);
        p.u32(d.transferred_order);
        p.u32(d.glossy_channels);
        p.f32(d.lobe_parameter);
        p.u32(d.glossy_flags);
        p.u32(d.dimension);
        p.u32(d.cluster_count);
        p.u32(d.pca_count);
        p.u32(n);
        for (float x : d.means) p.f32(x);
        for (float x : d.bases) p.f32(x);
        for (uint32_t id : d.cluster_ids) p.u32(id);
        for (float x : d.weights) p.f32(x);
        put_block(&file, kBlockCpca, payload);
    }
    // PROB
    for (size_t g = 0; g < d.grid_infos.size(); ++g) {
        const opal_prt_probe_grid_info& info = d.grid_infos[g];
        std::vector<uint8_t> payload;
        Writer p{&payload};
        for (float x : info.origin) p.f32(x);
        for (float x : info.cell_size) p.f32(x);
        for (uint32_t c : info.count) p.u32(c);
        p.u32(info.order);
        const uint64_t floats = uint64_t(info.count[0]) * info.count[1] * info.count[2] * info.order * info.order;
        for (uint64_t e = 0; e < floats; ++e) p.f32(d.grid_vectors[d.grid_offsets[g] + e]);
        put_block(&file, kBlockProbes, payload);
    }
    out->swap(file);
    return Status::Ok;
}

Status check_header(const uint8_t* bytes, size_t size, Message* m) {
    if (!bytes || size < kHeaderSize) {
        m->fail(OPAL_MESSAGE_PRT_ASSET_NOT_AN_ASSET, "corrupt file: %zu bytes is shorter than the %u-byte .opalprt header",
                size, kHeaderSize);
        return Status::CorruptData;
    }
    if (std::memcmp(bytes, kMagic, 8) != 0) {
        m->fail(OPAL_MESSAGE_PRT_ASSET_NOT_AN_ASSET, "corrupt file: the magic is not \"OPALPRT\\0\" (not an .opalprt file)");
        return Status::CorruptData;
    }
    const uint32_t version = get_u32(bytes + 8);
    if (version != OPAL_PRT_ASSET_FORMAT_VERSION) {
        m->fail(OPAL_MESSAGE_PRT_ASSET_FORMAT_VERSION, "corrupt file: format version %u; this loader reads version %d",
                version, OPAL_PRT_ASSET_FORMAT_VERSION);
        return Status::CorruptData;
    }
    if (get_u32(bytes + 12) != kHeaderSize) {
        m->fail(OPAL_MESSAGE_PRT_ASSET_FORMAT_VERSION, "corrupt file: header size %u; version 1 headers are %u bytes",
                get_u32(bytes + 12), kHeaderSize);
        return Status::CorruptData;
    }
    const uint32_t header_crc = get_u32(bytes + 60);
    if (crc32(bytes, 60) != header_crc) {
        m->fail(OPAL_MESSAGE_PRT_ASSET_CORRUPT, "corrupt file: the header's CRC-32 is 0x%08x but its bytes give 0x%08x",
                header_crc, crc32(bytes, 60));
        return Status::CorruptData;
    }
    if (bytes[20] != 1 || bytes[21] != 0 || bytes[22] != 0 || bytes[23] != 0) {
        m->fail(OPAL_MESSAGE_PRT_ASSET_CORRUPT,
                "corrupt file: SH convention (normalisation %u, phase %u, index order %u, channel layout %u) is not "
                "(1, 0, 0, 0)",
                bytes[20], bytes[21], bytes[22], bytes[23]);
        return Status::CorruptData;
    }
    return Status::Ok;
}

namespace {

// decode() after the file header passed check_header.
Status decode_body(const uint8_t* bytes, size_t size, Data* out, Message* m) {
    const uint32_t order = get_u32(bytes + 16), channels = get_u32(bytes + 24);
    const uint32_t n = get_u32(bytes + 44), triangles = get_u32(bytes + 48), block_count = get_u32(bytes + 52);
    if (order < OPAL_SH_MIN_ORDER || order > OPAL_SH_MAX_ORDER || (channels != 1 && channels != 3)) {
        m->set("corrupt file: SH order %u and %u channel(s); orders are %d..%d and channels 1 or 3", order, channels,
               OPAL_SH_MIN_ORDER, OPAL_SH_MAX_ORDER);
        return Status::CorruptData;
    }
    if (n == 0 || n > OPAL_PRT_ASSET_MAX_ELEMENTS || triangles == 0 || triangles > OPAL_PRT_ASSET_MAX_ELEMENTS) {
        m->set("corrupt file: %u vertices and %u triangles; each must be 1..%d", n, triangles,
               OPAL_PRT_ASSET_MAX_ELEMENTS);
        return Status::CorruptData;
    }
    if (block_count < 2 || block_count > 3 + OPAL_PRT_ASSET_MAX_PROBE_GRIDS || get_u32(bytes + 56) != 0) {
        m->set("corrupt file: block count %u (must be 2..%d) or reserved %u (must be 0)", block_count,
               3 + OPAL_PRT_ASSET_MAX_PROBE_GRIDS, get_u32(bytes + 56));
        return Status::CorruptData;
    }
    Data& d = *out;
    d.order = order;
    d.channels = channels;
    d.mode = get_u32(bytes + 28);
    d.bounces = get_u32(bytes + 32);
    d.flags = get_u32(bytes + 36);
    d.sample_layout = get_u32(bytes + 40);
    d.vertex_count = n;
    d.triangle_count = triangles;
    const uint32_t n2 = order * order;

    size_t offset = kHeaderSize;
    for (uint32_t b = 0; b < block_count; ++b) {
        if (size - offset < kBlockHeaderSize) {
            m->set("corrupt file: block %u of %u is cut off at byte %zu (the file has %zu bytes)", b, block_count,
                   offset, size);
            return Status::CorruptData;
        }
        const uint8_t* bh = bytes + offset;
        const uint32_t type = get_u32(bh);
        const uint64_t payload_size = get_u64(bh + 8);
        const uint32_t crc = get_u32(bh + 16);
        offset += kBlockHeaderSize;
        if (get_u32(bh + 4) != 0 || get_u32(bh + 20) != 0) {
            m->set("corrupt file: block %u (%s) has non-zero reserved fields", b, block_name(type));
            return Status::CorruptData;
        }
        if (payload_size > size - offset) {
            m->set("corrupt file: block %u (%s) claims %llu bytes but only %zu remain", b, block_name(type),
                   (unsigned long long)payload_size, size - offset);
            return Status::CorruptData;
        }
        const uint8_t* payload = bytes + offset;
        const size_t psize = size_t(payload_size);
        offset += psize;
        if (crc32(payload, psize) != crc) {
            m->set("corrupt file: block %u (%s) has CRC-32 0x%08x but its bytes give 0x%08x", b, block_name(type), crc,
                   crc32(payload, psize));
            return Status::CorruptData;
        }
        // The order: MESH, XFER, then CPCA (at most once), then PROB.
        const bool expected = (b == 0 && type == kBlockMesh) || (b == 1 && type == kBlockTransfer) ||
                              (b == 2 && type == kBlockCpca) || (b >= 2 && type == kBlockProbes);
        if (!expected) {
            m->set("corrupt file: block %u has type %s (0x%08x); the blocks must be MESH, XFER, an optional CPCA, "
                   "then PROB",
                   b, block_name(type), type);
            return Status::CorruptData;
        }
        Reader r{payload, psize};
        if (type == kBlockMesh) {
            uint32_t bits[3], has_albedo;
            if (!r.u32(&bits[0]) || !r.u32(&bits[1]) || !r.u32(&bits[2]) || !r.u32(&has_albedo)) {
                m->set("corrupt file: the MESH block is too short for its settings");
                return Status::CorruptData;
            }
            for (uint32_t x : bits)
                if (x != 0 && (x < 4 || x > 30)) {
                    m->set("corrupt file: the MESH block has quantisation bits %u; they must be 0 or 4..30", x);
                    return Status::CorruptData;
                }
            if (has_albedo > 1 || (has_albedo == 0 && bits[2] != 0)) {
                m->set("corrupt file: the MESH block's albedo flag is %u with albedo bits %u", has_albedo, bits[2]);
                return Status::CorruptData;
            }
            const uint64_t decoded = uint64_t(n) * (has_albedo ? 36 : 24) + uint64_t(triangles) * 12;
            if (!expansion_ok(decoded, r.left)) {
                m->set("corrupt file: the MESH block's %zu bytes cannot hold %u vertices and %u triangles (more than "
                       "%d times expansion)",
                       r.left, n, triangles, OPAL_PRT_ASSET_MAX_EXPANSION);
                return Status::CorruptData;
            }
            const uint32_t stored_faces = triangles + padding_faces(n, triangles);
            if (!check_draco_prefix(r.p, r.left, true, n, stored_faces, "MESH", m)) return Status::CorruptData;
            draco::DecoderBuffer buffer;
            buffer.Init(reinterpret_cast<const char*>(r.p), r.left);
            draco::Decoder decoder;
            auto decoded_mesh = decoder.DecodeMeshFromBuffer(&buffer);
            if (!decoded_mesh.ok()) {
                m->set("corrupt file: the MESH block's Draco stream does not decode: %s",
                       decoded_mesh.status().error_msg());
                return Status::CorruptData;
            }
            const draco::Mesh& mesh = *decoded_mesh.value();
            const int attributes = (bits[0] ? 1 : 2) + (bits[1] ? 1 : 2) + (has_albedo ? (bits[2] ? 1 : 2) : 0);
            if (mesh.num_points() != n || mesh.num_faces() != stored_faces || mesh.num_attributes() != attributes) {
                m->set("corrupt file: the MESH block decodes to %u points, %u faces and %d attributes; expected %u, %u "
                       "and %d",
                       mesh.num_points(), mesh.num_faces(), mesh.num_attributes(), n, stored_faces, attributes);
                return Status::CorruptData;
            }
            if (bits[0] || bits[1] || bits[2]) {
                std::vector<uint32_t> stored;
                if (!stored_quantisation(r.p, r.left, true, "MESH", &stored, m)) return Status::CorruptData;
                const char* names[3] = {"positions", "normals", "albedos"};
                int first = 0;
                for (int k = 0; k < (has_albedo ? 3 : 2); ++k) {
                    const int count = bits[k] ? 1 : 2;
                    if (!quantisation_matches(stored, first, count, bits[k], "MESH", names[k], m))
                        return Status::CorruptData;
                    first += count;
                }
            }
            d.positions.assign(3 * size_t(n), 0.0f);
            d.normals.assign(3 * size_t(n), 0.0f);
            int id = 0;
            if (!read_values(mesh, &id, draco::GeometryAttribute::POSITION, 3, bits[0], "MESH", "positions", m,
                             [&](uint32_t v, int k, float x) { d.positions[3 * size_t(v) + k] = x; }) ||
                !read_values(mesh, &id, draco::GeometryAttribute::GENERIC, 3, bits[1], "MESH", "normals", m,
                             [&](uint32_t v, int k, float x) { d.normals[3 * size_t(v) + k] = x; }))
                return Status::CorruptData;
            d.has_albedo = has_albedo == 1;
            if (d.has_albedo) {
                d.albedos.assign(3 * size_t(n), 0.0f);
                const bool quantised = bits[2] != 0;
                if (!read_values(mesh, &id, draco::GeometryAttribute::GENERIC, 3, bits[2], "MESH", "albedos", m,
                                 [&](uint32_t v, int k, float x) {
                                     // Quantisation may step just outside [0, 1]: clamp (documented).
                                     if (quantised) x = std::min(1.0f, std::max(0.0f, x));
                                     d.albedos[3 * size_t(v) + k] = x;
                                 }))
                    return Status::CorruptData;
            }
            d.indices.resize(3 * size_t(triangles));
            for (uint32_t t = 0; t < triangles; ++t) {
                const draco::Mesh::Face& face = mesh.face(draco::FaceIndex(t));
                for (int c = 0; c < 3; ++c) d.indices[3 * size_t(t) + c] = face[c].value();
            }
        } else if (type == kBlockTransfer) {
            uint32_t bits, reserved;
            if (!r.u32(&bits) || !r.u32(&reserved) || reserved != 0 || (bits != 0 && (bits < 4 || bits > 30))) {
                m->set("corrupt file: the XFER block's settings are cut off or invalid (bits must be 0 or 4..30)");
                return Status::CorruptData;
            }
            const uint64_t decoded = uint64_t(n) * channels * n2 * 4;
            if (!expansion_ok(decoded, r.left)) {
                m->set("corrupt file: the XFER block's %zu bytes cannot hold %u vertices x %u channel(s) x order %u^2 "
                       "(more than %d times expansion)",
                       r.left, n, channels, order, OPAL_PRT_ASSET_MAX_EXPANSION);
                return Status::CorruptData;
            }
            if (!check_draco_prefix(r.p, r.left, false, n, 0, "XFER", m)) return Status::CorruptData;
            draco::DecoderBuffer buffer;
            buffer.Init(reinterpret_cast<const char*>(r.p), r.left);
            draco::Decoder decoder;
            auto decoded_cloud = decoder.DecodePointCloudFromBuffer(&buffer);
            if (!decoded_cloud.ok()) {
                m->set("corrupt file: the XFER block's Draco stream does not decode: %s",
                       decoded_cloud.status().error_msg());
                return Status::CorruptData;
            }
            const draco::PointCloud& cloud = *decoded_cloud.value();
            const uint32_t attributes = channels * order * (bits ? 1 : 2);
            if (cloud.num_points() != n || uint32_t(cloud.num_attributes()) != attributes) {
                m->set("corrupt file: the XFER block decodes to %u points and %d attributes; expected %u and %u",
                       cloud.num_points(), cloud.num_attributes(), n, attributes);
                return Status::CorruptData;
            }
            if (bits) {
                std::vector<uint32_t> stored;
                if (!stored_quantisation(r.p, r.left, false, "XFER", &stored, m) ||
                    !quantisation_matches(stored, 0, int(attributes), bits, "XFER", "transfer bands", m))
                    return Status::CorruptData;
            }
            d.transfer.assign(size_t(n) * channels * n2, 0.0f);
            int id = 0;
            for (uint32_t c = 0; c < channels; ++c)
                for (uint32_t l = 0; l < order; ++l)
                    if (!read_values(cloud, &id, draco::GeometryAttribute::GENERIC, int(2 * l + 1), bits, "XFER",
                                     "transfer band", m, [&](uint32_t v, int k, float x) {
                                         d.transfer[(size_t(v) * channels + c) * n2 + l * l + uint32_t(k)] = x;
                                     }))
                        return Status::CorruptData;
        } else if (type == kBlockCpca) {
            const uint8_t* at;
            if (!r.take(36, &at)) {
                m->set("corrupt file: the CPCA block is too short for its settings");
                return Status::CorruptData;
            }
            d.has_glossy = true;
            d.light_order = get_u32(at);
            d.transferred_order = get_u32(at + 4);
            d.glossy_channels = get_u32(at + 8);
            d.lobe_parameter = get_f32(at + 12);
            d.glossy_flags = get_u32(at + 16);
            d.dimension = get_u32(at + 20);
            d.cluster_count = get_u32(at + 24);
            d.pca_count = get_u32(at + 28);
            const uint32_t samples = get_u32(at + 32);
            if (samples != n) {
                m->set("corrupt file: the CPCA block has %u samples but the mesh has %u vertices", samples, n);
                return Status::CorruptData;
            }
            if (d.dimension == 0 || d.dimension > 3 * 36 * 36 || d.cluster_count == 0 || d.cluster_count > n ||
                d.pca_count > d.dimension) {
                m->set("corrupt file: the CPCA block has dimension %u, %u clusters and %u PCA vectors (dimension must be "
                       "1..3888, clusters 1..%u, PCA vectors at most the dimension)",
                       d.dimension, d.cluster_count, d.pca_count, n);
                return Status::CorruptData;
            }
            const uint64_t means = uint64_t(d.cluster_count) * d.dimension;
            const uint64_t bases = means * d.pca_count;
            const uint64_t weights = uint64_t(n) * d.pca_count;
            const uint64_t need = 4 * (means + bases + n + weights);
            if (r.left != need) {
                m->set("corrupt file: the CPCA block holds %zu bytes of arrays but its counts need %llu", r.left,
                       (unsigned long long)need);
                return Status::CorruptData;
            }
            auto floats = [&](Vector<float>* v, uint64_t count) {
                const uint8_t* src = r.p;  // r.left == need was checked above
                r.p += 4 * count;
                r.left -= 4 * count;
                v->resize(size_t(count));
                for (uint64_t e = 0; e < count; ++e) (*v)[e] = get_f32(src + 4 * e);
            };
            floats(&d.means, means);
            floats(&d.bases, bases);
            const uint8_t* ids = r.p;
            r.p += 4 * size_t(n);
            r.left -= 4 * size_t(n);
            d.cluster_ids.resize(n);
            for (uint32_t s = 0; s < n; ++s) d.cluster_ids[s] = get_u32(ids + 4 * size_t(s));
            floats(&d.weights, weights);
        } else {  // kBlockProbes
            const uint8_t* at;
            if (!r.take(40, &at)) {
                m->set("corrupt file: PROB block %u is too short for its grid", b);
                return Status::CorruptData;
            }
            opal_prt_probe_grid_info info{};
            for (int a = 0; a < 3; ++a) {
                info.origin[a] = get_f32(at + 4 * a);
                info.cell_size[a] = get_f32(at + 12 + 4 * a);
                info.count[a] = get_u32(at + 24 + 4 * a);
            }
            info.order = get_u32(at + 36);
            if (info.order < OPAL_SH_MIN_ORDER || info.order > OPAL_SH_MAX_ORDER || info.count[0] == 0 ||
                info.count[1] == 0 || info.count[2] == 0 ||
                uint64_t(info.count[0]) * info.count[1] * info.count[2] > OPAL_PRT_PROBE_MAX_NODES) {
                m->set("corrupt file: PROB block %u has order %u and counts %u x %u x %u", b, info.order,
                       info.count[0], info.count[1], info.count[2]);
                return Status::CorruptData;
            }
            const uint64_t floats =
                uint64_t(info.count[0]) * info.count[1] * info.count[2] * info.order * info.order;
            if (r.left != 4 * floats) {
                m->set("corrupt file: PROB block %u holds %zu bytes of vectors but its grid needs %llu", b, r.left,
                       (unsigned long long)(4 * floats));
                return Status::CorruptData;
            }
            d.grid_infos.push_back(info);
            d.grid_offsets.push_back(d.grid_vectors.size());
            const size_t start = d.grid_vectors.size();
            d.grid_vectors.resize(start + size_t(floats));
            for (uint64_t e = 0; e < floats; ++e) d.grid_vectors[start + e] = get_f32(r.p + 4 * e);
        }
    }
    if (offset != size) {
        m->set("corrupt file: %zu bytes follow the last block", size - offset);
        return Status::CorruptData;
    }

    // Everything opal_prt_asset_create checks, on the decoded values.
    opal_prt_glossy_view glossy{};
    std::vector<opal_prt_probe_grid_view> grids(d.grid_infos.size());
    opal_prt_asset_desc desc{};
    describe(d, &glossy, grids.data(), &desc);
    if (!validate(desc, "corrupt file: ", m)) return Status::CorruptData;
    return Status::Ok;
}

}  // namespace

Status decode(const uint8_t* bytes, size_t size, Data* out, Message* m) {
    const Status header = check_header(bytes, size, m);
    if (header != Status::Ok) return header;
    const Status body = decode_body(bytes, size, out, m);
    if (body != Status::Ok) m->id = OPAL_MESSAGE_PRT_ASSET_CORRUPT;  // a bad value in a file is corruption
    return body;
}

}  // namespace opal::prt::asset
