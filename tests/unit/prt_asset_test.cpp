// .opalprt assets (opal_prt.h, ".opalprt assets"): create / get_desc / save / load through the C
// API; lossless round trips are bit-exact (CPCA and probe blocks included), the vertex order
// survives Draco, quantised round trips stay within the documented bound
// |y - x| <= r / 2^bits + 2^-21 a, and hostile bytes (every truncation, every single-byte
// flip, wrong magic or version, huge counts, inconsistent blocks) give OPAL_ERROR_CORRUPT_DATA
// without leaking. The transfer data are real unshadowed bakes (opal_prt_bake_diffuse, which
// casts no rays in that mode).
#include <opal/opal_prt.h>

#include "../fuzz/opalprt_checksums.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

// A context whose allocator counts live bytes and records the largest single request.
struct Counting {
    int64_t live = 0;
    size_t largest = 0;
    std::map<void*, size_t> blocks;
};

void* counting_allocate(size_t size, size_t alignment, void* user) {
    auto* c = static_cast<Counting*>(user);
    void* p = std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
    if (!p) return nullptr;
    c->live += int64_t(size);
    c->largest = std::max(c->largest, size);
    c->blocks[p] = size;
    return p;
}

void counting_free(void* memory, size_t size, void* user) {
    auto* c = static_cast<Counting*>(user);
    c->live -= int64_t(size);
    c->blocks.erase(memory);
    std::free(memory);
}

struct Context {
    Counting counting;
    opal_context context = nullptr;
    Context() {
        opal_context_desc cd;
        opal_context_desc_defaults(&cd);
        cd.allocate = counting_allocate;
        cd.free = counting_free;
        cd.allocator_user_data = &counting;
        cd.log_min_severity = OPAL_LOG_SEVERITY_ERROR;
        EXPECT_EQ(opal_context_create(&cd, &context), OPAL_OK);
    }
    ~Context() {
        EXPECT_EQ(opal_context_destroy(context), OPAL_OK);
        EXPECT_EQ(counting.live, 0) << "bytes leaked through the context allocator";
    }
};

// A grid of (nx x ny) vertices on a bumpy height field, optionally in a scrambled vertex order,
// with an unshadowed transfer baked at `order`.
struct Source {
    std::vector<float> positions, normals, albedos, transfer;
    std::vector<uint32_t> indices;
    uint32_t vertex_count = 0, triangle_count = 0, order = 3, channels = 3;
    // CPCA and probes (synthetic but arbitrary values).
    std::vector<float> means, bases, weights, grid_a, grid_b;
    std::vector<uint32_t> cluster_ids;
    opal_prt_glossy_view glossy{};
    opal_prt_probe_grid_view grids[2]{};
    bool with_glossy = false;
};

Source make_source(uint32_t nx, uint32_t ny, uint32_t order, uint32_t channels, bool scramble, bool glossy,
                   uint32_t seed = 1) {
    Source s;
    s.order = order;
    s.channels = channels;
    s.vertex_count = nx * ny;
    std::vector<uint32_t> slot(s.vertex_count);  // grid vertex -> stored index
    std::iota(slot.begin(), slot.end(), 0u);
    std::mt19937 rng(seed);
    if (scramble) std::shuffle(slot.begin(), slot.end(), rng);
    s.positions.resize(3 * s.vertex_count);
    s.normals.resize(3 * s.vertex_count);
    s.albedos.resize(3 * s.vertex_count);
    for (uint32_t j = 0; j < ny; ++j)
        for (uint32_t i = 0; i < nx; ++i) {
            const uint32_t v = slot[j * nx + i];
            const float x = float(i) / float(nx - 1) * 2.0f - 1.0f, y = float(j) / float(ny - 1) * 2.0f - 1.0f;
            const float z = 0.2f * std::sin(3.0f * x) * std::cos(2.0f * y);
            const float dzdx = 0.6f * std::cos(3.0f * x) * std::cos(2.0f * y);
            const float dzdy = -0.4f * std::sin(3.0f * x) * std::sin(2.0f * y);
            const float len = std::sqrt(dzdx * dzdx + dzdy * dzdy + 1.0f);
            const float p[3] = {x, y, z}, n[3] = {-dzdx / len, -dzdy / len, 1.0f / len};
            const float a[3] = {0.5f + 0.4f * x * x, 0.3f + 0.2f * (y + 1.0f), 0.8f};
            for (int k = 0; k < 3; ++k) {
                s.positions[3 * v + k] = p[k];
                s.normals[3 * v + k] = n[k];
                s.albedos[3 * v + k] = a[k];
            }
        }
    for (uint32_t j = 0; j + 1 < ny; ++j)
        for (uint32_t i = 0; i + 1 < nx; ++i) {
            const uint32_t a = slot[j * nx + i], b = slot[j * nx + i + 1], c = slot[(j + 1) * nx + i + 1],
                           d = slot[(j + 1) * nx + i];
            const uint32_t tri[6] = {a, b, c, a, c, d};
            s.indices.insert(s.indices.end(), tri, tri + 6);
        }
    s.triangle_count = uint32_t(s.indices.size() / 3);

    opal_prt_bake_desc bd;
    std::memset(&bd, 0, sizeof bd);
    bd.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    bd.header.size = sizeof bd;
    bd.positions = s.positions.data();
    bd.normals = s.normals.data();
    bd.albedos = s.albedos.data();
    bd.indices = s.indices.data();
    bd.vertex_count = s.vertex_count;
    bd.triangle_count = s.triangle_count;
    bd.order = order;
    bd.mode = OPAL_PRT_BAKE_MODE_UNSHADOWED;
    bd.rays_per_vertex = 64;
    bd.thread_count = 1;
    bd.channels = channels;
    bd.flags = OPAL_PRT_BAKE_INCLUDE_ALBEDO;  // RGB channels then differ
    s.transfer.resize(size_t(s.vertex_count) * channels * order * order);
    EXPECT_EQ(opal_prt_bake_diffuse(&bd, s.transfer.data(), s.transfer.size()), OPAL_OK);

    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    if (glossy) {
        s.with_glossy = true;
        const uint32_t light = 2, transferred = 2, clusters = 3, pca = 2, dim = 1 * 4 * 4;
        s.means.resize(clusters * dim);
        s.bases.resize(clusters * pca * dim);
        s.weights.resize(s.vertex_count * pca);
        s.cluster_ids.resize(s.vertex_count);
        for (float& x : s.means) x = u(rng);
        for (float& x : s.bases) x = u(rng);
        for (float& x : s.weights) x = u(rng) * 1e-3f;
        for (uint32_t v = 0; v < s.vertex_count; ++v) s.cluster_ids[v] = v % clusters;
        s.glossy.cpca = opal_prt_cpca_view{dim, clusters, pca, s.vertex_count, s.means.data(), s.bases.data(),
                                           s.cluster_ids.data(), s.weights.data()};
        s.glossy.light_order = light;
        s.glossy.transferred_order = transferred;
        s.glossy.channels = 1;
        s.glossy.lobe_parameter = 32.5f;
        s.glossy.flags = OPAL_PRT_GLOSSY_APPLY_LOBE;
    }
    s.grid_a.resize(2 * 3 * 2 * 9);
    s.grid_b.resize(1 * 1 * 4 * 16);
    for (float& x : s.grid_a) x = u(rng);
    for (float& x : s.grid_b) x = u(rng);
    s.grids[0].info = opal_prt_probe_grid_info{{-1.0f, -2.0f, 0.5f}, {0.5f, 0.25f, 1.0f}, {2, 3, 2}, 3};
    s.grids[0].vectors = s.grid_a.data();
    s.grids[1].info = opal_prt_probe_grid_info{{0.0f, 0.0f, 0.0f}, {1.0f, 1.0f, 2.0f}, {1, 1, 4}, 4};
    s.grids[1].vectors = s.grid_b.data();
    return s;
}

opal_prt_asset_desc desc_of(const Source& s, bool with_albedo = true, uint32_t grid_count = 2) {
    opal_prt_asset_desc d;
    std::memset(&d, 0, sizeof d);
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC;
    d.header.size = sizeof d;
    d.mesh = opal_prt_mesh_view{s.positions.data(), s.normals.data(), with_albedo ? s.albedos.data() : nullptr,
                                s.indices.data(), s.vertex_count, s.triangle_count};
    d.transfer.coefficients = s.transfer.data();
    d.transfer.order = s.order;
    d.transfer.channels = s.channels;
    d.transfer.mode = OPAL_PRT_BAKE_MODE_UNSHADOWED;
    d.transfer.flags = 0;
    d.transfer.sample_layout = OPAL_PRT_SAMPLE_LAYOUT_PER_VERTEX;
    d.glossy = s.with_glossy ? &s.glossy : nullptr;
    d.probe_grids = grid_count ? s.grids : nullptr;
    d.probe_grid_count = grid_count;
    return d;
}

opal_prt_asset_save_desc save_desc(uint32_t position, uint32_t normal, uint32_t albedo, uint32_t transfer) {
    opal_prt_asset_save_desc d;
    std::memset(&d, 0, sizeof d);
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_ASSET_SAVE_DESC;
    d.header.size = sizeof d;
    d.position_bits = position;
    d.normal_bits = normal;
    d.albedo_bits = albedo;
    d.transfer_bits = transfer;
    return d;
}

std::vector<uint8_t> save(opal_prt_asset asset, const opal_prt_asset_save_desc* desc) {
    uint64_t size = 0;
    EXPECT_EQ(opal_prt_asset_save_memory(asset, desc, nullptr, 0, &size), OPAL_OK) << opal_get_last_error_message();
    std::vector<uint8_t> bytes(size);
    uint64_t written = 0;
    EXPECT_EQ(opal_prt_asset_save_memory(asset, desc, bytes.data(), bytes.size(), &written), OPAL_OK);
    EXPECT_EQ(written, size);
    return bytes;
}

opal_prt_asset_desc get(opal_prt_asset asset) {
    opal_prt_asset_desc d;
    std::memset(&d, 0, sizeof d);
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC;
    d.header.size = sizeof d;
    EXPECT_EQ(opal_prt_asset_get_desc(asset, &d), OPAL_OK) << opal_get_last_error_message();
    return d;
}

bool same_bits(const float* a, const float* b, size_t count) { return std::memcmp(a, b, count * sizeof(float)) == 0; }

std::vector<float> normalised(const std::vector<float>& normals) {
    std::vector<float> out(normals.size());
    for (size_t v = 0; v < normals.size() / 3; ++v) {
        const double l = std::sqrt(double(normals[3 * v]) * normals[3 * v] + double(normals[3 * v + 1]) * normals[3 * v + 1] +
                                   double(normals[3 * v + 2]) * normals[3 * v + 2]);
        for (int k = 0; k < 3; ++k) out[3 * v + k] = float(double(normals[3 * v + k]) / l);
    }
    return out;
}

// Compares a loaded asset with its source bit for bit.
void expect_bit_exact(const Source& s, const opal_prt_asset_desc& d, bool with_albedo) {
    ASSERT_EQ(d.mesh.vertex_count, s.vertex_count);
    ASSERT_EQ(d.mesh.triangle_count, s.triangle_count);
    EXPECT_TRUE(same_bits(d.mesh.positions, s.positions.data(), s.positions.size()));
    const std::vector<float> n = normalised(s.normals);
    EXPECT_TRUE(same_bits(d.mesh.normals, n.data(), n.size()));
    if (with_albedo) {
        ASSERT_NE(d.mesh.albedos, nullptr);
        EXPECT_TRUE(same_bits(d.mesh.albedos, s.albedos.data(), s.albedos.size()));
    } else {
        EXPECT_EQ(d.mesh.albedos, nullptr);
    }
    EXPECT_EQ(std::memcmp(d.mesh.indices, s.indices.data(), s.indices.size() * 4), 0);
    EXPECT_EQ(d.transfer.order, s.order);
    EXPECT_EQ(d.transfer.channels, s.channels);
    EXPECT_TRUE(same_bits(d.transfer.coefficients, s.transfer.data(), s.transfer.size()));
    if (s.with_glossy) {
        ASSERT_NE(d.glossy, nullptr);
        const opal_prt_cpca_view& c = d.glossy->cpca;
        EXPECT_EQ(c.dimension, s.glossy.cpca.dimension);
        EXPECT_EQ(c.cluster_count, s.glossy.cpca.cluster_count);
        EXPECT_EQ(c.pca_count, s.glossy.cpca.pca_count);
        EXPECT_EQ(c.sample_count, s.vertex_count);
        EXPECT_TRUE(same_bits(c.means, s.means.data(), s.means.size()));
        EXPECT_TRUE(same_bits(c.bases, s.bases.data(), s.bases.size()));
        EXPECT_TRUE(same_bits(c.weights, s.weights.data(), s.weights.size()));
        EXPECT_EQ(std::memcmp(c.cluster_ids, s.cluster_ids.data(), s.cluster_ids.size() * 4), 0);
        EXPECT_EQ(d.glossy->light_order, s.glossy.light_order);
        EXPECT_EQ(d.glossy->transferred_order, s.glossy.transferred_order);
        EXPECT_EQ(d.glossy->channels, s.glossy.channels);
        EXPECT_EQ(d.glossy->lobe_parameter, s.glossy.lobe_parameter);
        EXPECT_EQ(d.glossy->flags, s.glossy.flags);
    }
    ASSERT_EQ(d.probe_grid_count, 2u);
    for (int g = 0; g < 2; ++g) {
        EXPECT_EQ(std::memcmp(&d.probe_grids[g].info, &s.grids[g].info, sizeof(opal_prt_probe_grid_info)), 0);
    }
    EXPECT_TRUE(same_bits(d.probe_grids[0].vectors, s.grid_a.data(), s.grid_a.size()));
    EXPECT_TRUE(same_bits(d.probe_grids[1].vectors, s.grid_b.data(), s.grid_b.size()));
}

TEST(PrtAsset, LosslessMemoryRoundTripIsBitExactIncludingCpcaAndProbes) {
    Context c;
    const Source s = make_source(12, 9, 4, 3, false, true);
    opal_prt_asset_desc d = desc_of(s);
    opal_prt_asset asset = nullptr;
    ASSERT_EQ(opal_prt_asset_create(c.context, &d, &asset), OPAL_OK) << opal_get_last_error_message();
    expect_bit_exact(s, get(asset), true);
    const std::vector<uint8_t> bytes = save(asset, nullptr);
    ASSERT_GT(bytes.size(), 64u);
    EXPECT_EQ(std::memcmp(bytes.data(), "OPALPRT", 8), 0);
    opal_prt_asset loaded = nullptr;
    ASSERT_EQ(opal_prt_asset_load_memory(c.context, bytes.data(), bytes.size(), &loaded), OPAL_OK)
        << opal_get_last_error_message();
    const opal_prt_asset_desc ld = get(loaded);
    expect_bit_exact(s, ld, true);
    EXPECT_EQ(ld.transfer.mode, uint32_t(OPAL_PRT_BAKE_MODE_UNSHADOWED));
    EXPECT_EQ(ld.transfer.sample_layout, uint32_t(OPAL_PRT_SAMPLE_LAYOUT_PER_VERTEX));
    // Saving the loaded asset gives the identical file.
    EXPECT_EQ(save(loaded, nullptr), bytes);
    // get_desc's output makes an identical asset.
    opal_prt_asset copy = nullptr;
    ASSERT_EQ(opal_prt_asset_create(c.context, &ld, &copy), OPAL_OK);
    EXPECT_EQ(save(copy, nullptr), bytes);
    EXPECT_EQ(opal_prt_asset_destroy(copy), OPAL_OK);
    EXPECT_EQ(opal_prt_asset_destroy(loaded), OPAL_OK);
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
}

TEST(PrtAsset, FileRoundTripWithoutAlbedoOrGlossyAndSaveAfterLoadIsIdentical) {
    Context c;
    const Source s = make_source(7, 6, 2, 1, false, false);
    opal_prt_asset_desc d = desc_of(s, false);
    opal_prt_asset asset = nullptr;
    ASSERT_EQ(opal_prt_asset_create(c.context, &d, &asset), OPAL_OK) << opal_get_last_error_message();
    const std::string path = ::testing::TempDir() + "prt_asset_test_" + std::to_string(getpid()) + ".opalprt";
    ASSERT_EQ(opal_prt_asset_save_file(asset, nullptr, path.c_str()), OPAL_OK) << opal_get_last_error_message();
    opal_prt_asset loaded = nullptr;
    ASSERT_EQ(opal_prt_asset_load_file(c.context, path.c_str(), &loaded), OPAL_OK) << opal_get_last_error_message();
    const opal_prt_asset_desc ld = get(loaded);
    EXPECT_EQ(ld.glossy, nullptr);
    expect_bit_exact(s, ld, false);
    // The file holds exactly what save_memory gives, and a re-save of the load is identical.
    std::vector<uint8_t> from_file;
    {
        std::FILE* f = std::fopen(path.c_str(), "rb");
        ASSERT_NE(f, nullptr);
        int ch;
        while ((ch = std::fgetc(f)) != EOF) from_file.push_back(uint8_t(ch));
        std::fclose(f);
    }
    EXPECT_EQ(from_file, save(asset, nullptr));
    EXPECT_EQ(save(loaded, nullptr), from_file);
    std::remove(path.c_str());
    EXPECT_EQ(opal_prt_asset_destroy(loaded), OPAL_OK);
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
}

// Hosts bind the transfer to their own vertex buffers by index: Draco must not reorder. The
// vertices are shuffled, so neighbours in memory are far apart in space; every vertex must come
// back at its own index, losslessly and quantised.
TEST(PrtAsset, VertexOrderIsPreservedLosslessAndQuantised) {
    Context c;
    const Source s = make_source(16, 16, 3, 3, true, false, 7);
    opal_prt_asset_desc d = desc_of(s);
    opal_prt_asset asset = nullptr;
    ASSERT_EQ(opal_prt_asset_create(c.context, &d, &asset), OPAL_OK);
    for (uint32_t bits : {0u, 10u}) {
        const opal_prt_asset_save_desc sd = save_desc(bits, bits, bits, bits);
        const std::vector<uint8_t> bytes = save(asset, &sd);
        opal_prt_asset loaded = nullptr;
        ASSERT_EQ(opal_prt_asset_load_memory(c.context, bytes.data(), bytes.size(), &loaded), OPAL_OK)
            << opal_get_last_error_message();
        const opal_prt_asset_desc ld = get(loaded);
        EXPECT_EQ(std::memcmp(ld.mesh.indices, s.indices.data(), s.indices.size() * 4), 0) << bits;
        // Position bound for 10 bits over a range of 2: 2 / 1024 + small; neighbours are >= 2/15 apart.
        for (uint32_t v = 0; v < s.vertex_count; ++v)
            for (int k = 0; k < 3; ++k)
                ASSERT_NEAR(ld.mesh.positions[3 * v + k], s.positions[3 * v + k], bits ? 2.0 / 1024 + 1e-6 : 0.0)
                    << "vertex " << v << " bits " << bits;
        const uint32_t n2 = s.order * s.order;
        for (uint32_t v = 0; v < s.vertex_count; ++v)
            ASSERT_NEAR(ld.transfer.coefficients[v * 3 * n2], s.transfer[v * 3 * n2], bits ? 4.0 / 1024 : 0.0) << v;
        EXPECT_EQ(opal_prt_asset_destroy(loaded), OPAL_OK);
    }
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
}

// |y - x| <= r / 2^bits + 2^-21 a per attribute (opal_prt.h, QUANTISATION), with r the
// attribute's largest component range and a its largest |component|.
void expect_within_bound(const float* original, const float* decoded, uint32_t vertex_count, uint32_t stride,
                         uint32_t first, uint32_t components, uint32_t bits, const char* what) {
    std::vector<float> lo(components, INFINITY), hi(components, -INFINITY);
    double a = 0.0;
    for (uint32_t v = 0; v < vertex_count; ++v)
        for (uint32_t k = 0; k < components; ++k) {
            const float x = original[size_t(v) * stride + first + k];
            lo[k] = std::min(lo[k], x);
            hi[k] = std::max(hi[k], x);
            a = std::max(a, double(std::fabs(x)));
        }
    double r = 0.0;
    for (uint32_t k = 0; k < components; ++k) r = std::max(r, double(hi[k]) - double(lo[k]));
    const double bound = r / std::ldexp(1.0, int(bits)) + std::ldexp(a, -21);
    double worst = 0.0;
    for (uint32_t v = 0; v < vertex_count; ++v)
        for (uint32_t k = 0; k < components; ++k) {
            const size_t e = size_t(v) * stride + first + k;
            worst = std::max(worst, std::fabs(double(decoded[e]) - double(original[e])));
        }
    EXPECT_LE(worst, bound) << what << " at " << bits << " bits (range " << r << ")";
    EXPECT_GT(worst, 0.0) << what << " at " << bits << " bits should be lossy";
}

TEST(PrtAsset, QuantisedRoundTripStaysWithinTheDocumentedBound) {
    Context c;
    const Source s = make_source(20, 15, 5, 3, false, true);
    opal_prt_asset_desc d = desc_of(s);
    opal_prt_asset asset = nullptr;
    ASSERT_EQ(opal_prt_asset_create(c.context, &d, &asset), OPAL_OK);
    const std::vector<float> n = normalised(s.normals);
    for (uint32_t bits : {8u, 12u, 16u}) {
        const opal_prt_asset_save_desc sd = save_desc(bits, bits, bits, bits);
        const std::vector<uint8_t> bytes = save(asset, &sd);
        opal_prt_asset loaded = nullptr;
        ASSERT_EQ(opal_prt_asset_load_memory(c.context, bytes.data(), bytes.size(), &loaded), OPAL_OK)
            << opal_get_last_error_message();
        const opal_prt_asset_desc ld = get(loaded);
        expect_within_bound(s.positions.data(), ld.mesh.positions, s.vertex_count, 3, 0, 3, bits, "positions");
        expect_within_bound(n.data(), ld.mesh.normals, s.vertex_count, 3, 0, 3, bits, "normals");
        expect_within_bound(s.albedos.data(), ld.mesh.albedos, s.vertex_count, 3, 0, 3, bits, "albedos");
        for (uint32_t v = 0; v < 3 * s.vertex_count; ++v) {
            ASSERT_GE(ld.mesh.albedos[v], 0.0f);
            ASSERT_LE(ld.mesh.albedos[v], 1.0f);
        }
        const uint32_t n2 = s.order * s.order;
        for (uint32_t ch = 0; ch < 3; ++ch)
            for (uint32_t l = 0; l < s.order; ++l) {
                const std::string what = "transfer channel " + std::to_string(ch) + " band " + std::to_string(l);
                if (l == 3) continue;  // the clamped cosine has no band 3: all zero, stored exactly
                expect_within_bound(s.transfer.data(), ld.transfer.coefficients, s.vertex_count, 3 * n2,
                                    ch * n2 + l * l, 2 * l + 1, bits, what.c_str());
            }
        EXPECT_EQ(std::memcmp(ld.mesh.indices, s.indices.data(), s.indices.size() * 4), 0);
        // CPCA and probes are stored raw whatever the quantisation.
        EXPECT_TRUE(same_bits(ld.glossy->cpca.means, s.means.data(), s.means.size()));
        EXPECT_TRUE(same_bits(ld.probe_grids[0].vectors, s.grid_a.data(), s.grid_a.size()));
        EXPECT_EQ(opal_prt_asset_destroy(loaded), OPAL_OK);
    }
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
}

// A small valid file for the hostile-input tests.
std::vector<uint8_t> small_file(Context& c, bool glossy = true) {
    const Source s = make_source(3, 3, 2, 1, false, glossy);
    opal_prt_asset_desc d = desc_of(s, true, 1);
    opal_prt_asset asset = nullptr;
    EXPECT_EQ(opal_prt_asset_create(c.context, &d, &asset), OPAL_OK);
    std::vector<uint8_t> bytes = save(asset, nullptr);
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
    return bytes;
}

void expect_corrupt(Context& c, const std::vector<uint8_t>& bytes, const char* needle, const std::string& what,
                    uint32_t id = OPAL_MESSAGE_PRT_ASSET_CORRUPT) {
    opal_prt_asset out = reinterpret_cast<opal_prt_asset>(uintptr_t(1));
    EXPECT_EQ(opal_prt_asset_load_memory(c.context, bytes.data(), bytes.size(), &out), OPAL_ERROR_CORRUPT_DATA) << what;
    EXPECT_EQ(out, nullptr) << what;
    EXPECT_EQ(opal_get_last_message_id(), id) << what;
    if (needle) {
        EXPECT_NE(std::string(opal_get_last_error_message()).find(needle), std::string::npos)
            << what << ": " << opal_get_last_error_message();
    }
}

TEST(PrtAsset, TruncationAtEveryByteIsCorruptData) {
    Context c;
    const std::vector<uint8_t> bytes = small_file(c);
    for (size_t length = 0; length < bytes.size(); ++length) {
        std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + length);
        if (cut.empty()) cut.reserve(1);
        opal_prt_asset out = nullptr;
        const uint8_t dummy = 0;
        EXPECT_EQ(opal_prt_asset_load_memory(c.context, cut.empty() ? &dummy : cut.data(), cut.size(), &out),
                  OPAL_ERROR_CORRUPT_DATA)
            << "length " << length;
        EXPECT_EQ(out, nullptr);
    }
    // One byte too many is refused too.
    std::vector<uint8_t> longer = bytes;
    longer.push_back(0);
    expect_corrupt(c, longer, "follow the last block", "trailing byte");
}

TEST(PrtAsset, EverySingleByteFlipIsCorruptData) {
    Context c;
    const std::vector<uint8_t> bytes = small_file(c);
    for (size_t at = 0; at < bytes.size(); ++at)
        for (uint8_t mask : {uint8_t(0x01), uint8_t(0x80), uint8_t(0xFF)}) {
            std::vector<uint8_t> flipped = bytes;
            flipped[at] ^= mask;
            opal_prt_asset out = nullptr;
            ASSERT_EQ(opal_prt_asset_load_memory(c.context, flipped.data(), flipped.size(), &out), OPAL_ERROR_CORRUPT_DATA)
                << "byte " << at << " ^ " << int(mask);
            ASSERT_EQ(out, nullptr);
        }
}

// The same flips with the checksums rewritten to match, so they reach the block decoders: each
// either still loads (a change the format cannot tell from real data, e.g. a coordinate) or
// is refused as CORRUPT_DATA; nothing else, and nothing leaks (checked by ~Context).
TEST(PrtAsset, FlipsBehindValidChecksumsLoadOrAreCorruptData) {
    Context c;
    const std::vector<uint8_t> bytes = small_file(c);
    size_t refused = 0, loaded = 0;
    for (size_t at = 0; at < bytes.size(); ++at) {
        std::vector<uint8_t> flipped = bytes;
        flipped[at] ^= 0x5A;
        opalprt_test::fix_checksums(&flipped);
        opal_prt_asset out = nullptr;
        const opal_result r = opal_prt_asset_load_memory(c.context, flipped.data(), flipped.size(), &out);
        ASSERT_TRUE(r == OPAL_OK || r == OPAL_ERROR_CORRUPT_DATA) << "byte " << at << ": " << r;
        if (r == OPAL_OK) {
            ASSERT_NE(out, nullptr);
            EXPECT_EQ(opal_prt_asset_destroy(out), OPAL_OK);
            ++loaded;
        } else {
            ++refused;
        }
    }
    // Both happen: flips in raw floats load, flips in counts, types and Draco streams do not.
    EXPECT_GT(refused, 0u);
    EXPECT_GT(loaded, 0u);
}

TEST(PrtAsset, WrongMagicVersionAndConventionAreNamed) {
    Context c;
    const std::vector<uint8_t> bytes = small_file(c);
    std::vector<uint8_t> f = bytes;
    f[0] = 'X';
    expect_corrupt(c, f, "magic", "magic", OPAL_MESSAGE_PRT_ASSET_NOT_AN_ASSET);
    expect_corrupt(c, std::vector<uint8_t>(bytes.begin(), bytes.begin() + 63), "shorter", "63 bytes",
                   OPAL_MESSAGE_PRT_ASSET_NOT_AN_ASSET);
    f = bytes;
    opalprt_test::write_u32(&f[8], 2);
    opalprt_test::fix_checksums(&f);
    expect_corrupt(c, f, "format version 2", "version 2", OPAL_MESSAGE_PRT_ASSET_FORMAT_VERSION);
    f = bytes;
    f[21] = 1;  // Condon-Shortley phase
    opalprt_test::fix_checksums(&f);
    expect_corrupt(c, f, "convention", "phase");
    f = bytes;
    f[70] ^= 1;  // first block's payload size, checksums left alone
    expect_corrupt(c, f, "", "block size");
}

TEST(PrtAsset, HugeCountsAreRefusedBeforeAllocating) {
    Context c;
    const std::vector<uint8_t> bytes = small_file(c);
    const size_t largest_before = c.counting.largest;
    struct Case {
        size_t offset;
        uint32_t value;
        const char* needle;
    } cases[] = {
        {44, 0xFFFFFFFFu, "vertices"},     // vertex count beyond the limit
        {44, 60000000u, "expansion"},      // within the limit but not justified by the bytes
        {48, 60000000u, "expansion"},      // triangle count
        {52, 1000u, "block count"},        // block count
        {16, 7u, "order"},                 // SH order 7
        {24, 2u, "channels"},              // 2 channels
        {64 + 8, 0xFFFFFF00u, "claims"},   // MESH payload size
    };
    for (const Case& k : cases) {
        std::vector<uint8_t> f = bytes;
        opalprt_test::write_u32(&f[k.offset], k.value);
        opalprt_test::fix_checksums(&f);
        expect_corrupt(c, f, k.needle, "offset " + std::to_string(k.offset));
    }
    // No allocation through the context larger than the asset object itself plus the tiny arrays.
    EXPECT_LE(c.counting.largest, std::max<size_t>(largest_before, 4096));
}

// Edits one u32 of the CPCA block (found by walking the blocks) and re-checksums.
std::vector<uint8_t> edit_block(const std::vector<uint8_t>& bytes, uint32_t type, size_t field, uint32_t value) {
    std::vector<uint8_t> f = bytes;
    size_t offset = 64;
    while (offset + 24 <= f.size()) {
        const uint32_t t = opalprt_test::read_u32(&f[offset]);
        const uint32_t size = opalprt_test::read_u32(&f[offset + 8]);
        if (t == type) {
            opalprt_test::write_u32(&f[offset + 24 + field], value);
            break;
        }
        offset += 24 + size;
    }
    opalprt_test::fix_checksums(&f);
    return f;
}

TEST(PrtAsset, InconsistentBlocksAreCorruptData) {
    Context c;
    const std::vector<uint8_t> bytes = small_file(c);
    const uint32_t cpca = 'C' | 'P' << 8 | 'C' << 16 | uint32_t('A') << 24;
    const uint32_t mesh = 'M' | 'E' << 8 | 'S' << 16 | uint32_t('H') << 24;
    const uint32_t prob = 'P' | 'R' << 8 | 'O' << 16 | uint32_t('B') << 24;
    expect_corrupt(c, edit_block(bytes, cpca, 32, 10), "samples", "CPCA sample count");
    expect_corrupt(c, edit_block(bytes, cpca, 24, 2000), "clusters", "CPCA cluster count");
    expect_corrupt(c, edit_block(bytes, cpca, 20, 17), "counts need", "CPCA dimension");
    expect_corrupt(c, edit_block(bytes, cpca, 16, 2), "glossy->flags", "CPCA flags");
    expect_corrupt(c, edit_block(bytes, cpca, 36 + 16 * 3 * 4 + 16 * 2 * 3 * 4, 9), "cluster_ids", "cluster id");
    expect_corrupt(c, edit_block(bytes, mesh, 0, 3), "quantisation bits", "mesh bits");
    expect_corrupt(c, edit_block(bytes, mesh, 12, 0), "", "albedo flag off");
    expect_corrupt(c, edit_block(bytes, prob, 24, 3), "needs", "probe count");
    // Vertex count in the header disagreeing with the Draco streams.
    std::vector<uint8_t> f = bytes;
    opalprt_test::write_u32(&f[44], 8);
    opalprt_test::fix_checksums(&f);
    expect_corrupt(c, f, "points", "vertex count");
    // Blocks out of order: swap the MESH block's type with the XFER one.
    f = bytes;
    const uint32_t mesh_size = opalprt_test::read_u32(&f[64 + 8]);
    opalprt_test::write_u32(&f[64], opalprt_test::read_u32(&f[64 + 24 + mesh_size]));
    opalprt_test::fix_checksums(&f);
    expect_corrupt(c, f, "must be MESH", "order");
    // A NaN smuggled into a probe vector behind a valid checksum.
    expect_corrupt(c, edit_block(bytes, prob, 40, 0x7FC00000u), "finite", "NaN probe");
}

// A quantised file whose MESH or XFER settings claim other bits than its Draco streams hold
// (each edit keeps the attribute count: quantised stays quantised) is CORRUPT_DATA.
TEST(PrtAsset, QuantisationBitsMustMatchTheDracoStreams) {
    Context c;
    const Source s = make_source(6, 5, 3, 3, false, false);
    opal_prt_asset_desc d = desc_of(s, true, 0);
    opal_prt_asset asset = nullptr;
    ASSERT_EQ(opal_prt_asset_create(c.context, &d, &asset), OPAL_OK) << opal_get_last_error_message();
    const opal_prt_asset_save_desc quantised = save_desc(14, 12, 10, 16);
    const std::vector<uint8_t> bytes = save(asset, &quantised);
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
    opal_prt_asset loaded = nullptr;
    ASSERT_EQ(opal_prt_asset_load_memory(c.context, bytes.data(), bytes.size(), &loaded), OPAL_OK)
        << opal_get_last_error_message();
    EXPECT_EQ(opal_prt_asset_destroy(loaded), OPAL_OK);
    const uint32_t mesh = 'M' | 'E' << 8 | 'S' << 16 | uint32_t('H') << 24;
    const uint32_t xfer = 'X' | 'F' << 8 | 'E' << 16 | uint32_t('R') << 24;
    expect_corrupt(c, edit_block(bytes, mesh, 0, 12), "positions use 12 quantisation bits", "position bits");
    expect_corrupt(c, edit_block(bytes, mesh, 4, 14), "normals use 14 quantisation bits", "normal bits");
    expect_corrupt(c, edit_block(bytes, mesh, 8, 11), "albedos use 11 quantisation bits", "albedo bits");
    expect_corrupt(c, edit_block(bytes, xfer, 0, 18), "transfer bands use 18 quantisation bits", "transfer bits");
}

TEST(PrtAsset, IoErrorsAreNamed) {
    Context c;
    opal_prt_asset out = nullptr;
    EXPECT_EQ(opal_prt_asset_load_file(c.context, "/nonexistent/dir/x.opalprt", &out), OPAL_ERROR_IO);
    EXPECT_NE(std::string(opal_get_last_error_message()).find("/nonexistent/dir/x.opalprt"), std::string::npos);
    EXPECT_EQ(out, nullptr);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_IO_FAILED));
    EXPECT_EQ(std::string(opal_get_last_error_message()).rfind("opal_prt_asset_load_file: ", 0), 0u)
        << opal_get_last_error_message();
    EXPECT_EQ(opal_prt_asset_load_file(c.context, "/", &out), OPAL_ERROR_IO);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_IO_FAILED)) << "a directory";
    EXPECT_NE(std::string(opal_get_last_error_message()).find("a directory"), std::string::npos);
    const Source s = make_source(3, 3, 2, 1, false, false);
    opal_prt_asset_desc d = desc_of(s, false, 0);
    opal_prt_asset asset = nullptr;
    ASSERT_EQ(opal_prt_asset_create(c.context, &d, &asset), OPAL_OK);
    EXPECT_EQ(opal_prt_asset_save_file(asset, nullptr, "/nonexistent/dir/x.opalprt"), OPAL_ERROR_IO);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_IO_FAILED));
    EXPECT_NE(std::string(opal_get_last_error_message()).find("nonexistent"), std::string::npos);
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
}

// A file that is not an asset is refused from its 64-byte header, before the rest is read: a
// sparse 64 GiB file (no disk used) would otherwise be read, or allocated, whole.
TEST(PrtAsset, NonAssetFilesAreRefusedFromTheirHeader) {
    Context c;
    const std::string path = ::testing::TempDir() + "opal_not_an_asset.bin";
    std::FILE* file = std::fopen(path.c_str(), "wb");
    ASSERT_NE(file, nullptr);
    std::fputs("PK\x03\x04 this is a zip archive, not an .opalprt asset.................................", file);
    std::fclose(file);
    ASSERT_EQ(truncate(path.c_str(), off_t(64) << 30), 0) << "sparse files";
    opal_prt_asset out = nullptr;
    EXPECT_EQ(opal_prt_asset_load_file(c.context, path.c_str(), &out), OPAL_ERROR_CORRUPT_DATA);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_ASSET_NOT_AN_ASSET));
    EXPECT_NE(std::string(opal_get_last_error_message()).find("magic"), std::string::npos)
        << opal_get_last_error_message();
    EXPECT_EQ(out, nullptr);
    std::remove(path.c_str());
}

// Vertices no triangle references (more than 3 per triangle) save and load back bit-exact.
TEST(PrtAsset, UnreferencedVerticesRoundTrip) {
    Context c;
    for (const uint32_t vertices : {4u, 7u}) {
        const uint32_t triangles = vertices == 4 ? 1 : 2;
        std::vector<float> positions(3 * vertices), normals(3 * vertices), transfer(size_t(vertices) * 4);
        for (uint32_t v = 0; v < vertices; ++v) {
            positions[3 * v] = float(v);
            positions[3 * v + 1] = float(v * v) * 0.25f;
            positions[3 * v + 2] = -float(v) * 0.5f;
            normals[3 * v + 2] = 1.0f;
            for (uint32_t k = 0; k < 4; ++k) transfer[4 * v + k] = 0.1f * float(v) + 0.01f * float(k);
        }
        const std::vector<uint32_t> indices = {0, 1, 2, 2, 1, 3};
        opal_prt_asset_desc d = {};
        d.header = {OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC, sizeof(d), nullptr};
        d.mesh = opal_prt_mesh_view{positions.data(), normals.data(), nullptr, indices.data(), vertices, triangles};
        d.transfer.coefficients = transfer.data();
        d.transfer.order = 2;
        d.transfer.channels = 1;
        d.transfer.mode = OPAL_PRT_BAKE_MODE_UNSHADOWED;
        d.transfer.sample_layout = OPAL_PRT_SAMPLE_LAYOUT_PER_VERTEX;
        opal_prt_asset asset = nullptr;
        ASSERT_EQ(opal_prt_asset_create(c.context, &d, &asset), OPAL_OK) << opal_get_last_error_message();
        uint64_t size = 0;
        ASSERT_EQ(opal_prt_asset_save_memory(asset, nullptr, nullptr, 0, &size), OPAL_OK) << opal_get_last_error_message();
        std::vector<uint8_t> bytes(size);
        ASSERT_EQ(opal_prt_asset_save_memory(asset, nullptr, bytes.data(), size, &size), OPAL_OK);
        opal_prt_asset loaded = nullptr;
        ASSERT_EQ(opal_prt_asset_load_memory(c.context, bytes.data(), size, &loaded), OPAL_OK)
            << vertices << " vertices, " << triangles << " triangle(s): " << opal_get_last_error_message();
        const opal_prt_asset_desc back = get(loaded);
        ASSERT_EQ(back.mesh.vertex_count, vertices);
        EXPECT_EQ(std::memcmp(back.mesh.positions, positions.data(), positions.size() * 4), 0);
        EXPECT_EQ(std::memcmp(back.transfer.coefficients, transfer.data(), transfer.size() * 4), 0);
        EXPECT_EQ(std::memcmp(back.mesh.indices, indices.data(), size_t(triangles) * 12), 0);
        EXPECT_EQ(opal_prt_asset_destroy(loaded), OPAL_OK);
        EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
    }
}

// One lighting object draws one light order: an asset whose glossy matrices take another order
// of light than its diffuse transfer has no lighting desc.
TEST(PrtAsset, LightingDescRefusesMixedLightOrders) {
    Context c;
    const Source s = make_source(4, 4, 3, 3, false, true);  // order-3 transfer, order-2 glossy light
    opal_prt_asset_desc d = desc_of(s);
    opal_prt_asset asset = nullptr;
    ASSERT_EQ(opal_prt_asset_create(c.context, &d, &asset), OPAL_OK) << opal_get_last_error_message();
    opal_prt_lighting_desc out;
    EXPECT_EQ(opal_prt_asset_lighting_desc(asset, nullptr, &out), OPAL_ERROR_UNSUPPORTED);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_ASSET_MIXED_ORDERS))
        << opal_get_last_error_message();
    const float negative[3] = {1.0f, -1.0f, 1.0f};
    EXPECT_EQ(opal_prt_asset_lighting_desc(asset, negative, &out), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_SPECULAR_COLOR));
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
}

// A buffer larger than the process can address only exists where size_t is narrower than 64 bits
// (its own suite, so that the skip elsewhere hides no other PrtAsset test).
TEST(PrtAssetAddressSpace, LoadMemoryRefusesMoreThanTheProcessCanAddress) {
    if (uint64_t(SIZE_MAX) == UINT64_MAX) GTEST_SKIP() << "size_t holds every uint64_t size here";
    Context c;
    const uint8_t byte = 0;
    opal_prt_asset out = nullptr;
    EXPECT_EQ(opal_prt_asset_load_memory(c.context, &byte, uint64_t(SIZE_MAX) + 1, &out), OPAL_ERROR_CORRUPT_DATA);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_ASSET_TOO_LARGE));
    EXPECT_EQ(out, nullptr);
}

TEST(PrtAsset, BadArgumentsAreNamedAndStaleHandlesRejected) {
    Context c;
    const Source s = make_source(4, 4, 3, 3, false, true);
    opal_prt_asset out = nullptr;
    opal_prt_asset_desc d = desc_of(s);
    EXPECT_EQ(opal_prt_asset_create(nullptr, &d, &out), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_prt_asset_create(c.context, nullptr, &out), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_prt_asset_create(c.context, &d, nullptr), OPAL_ERROR_INVALID_ARGUMENT);
    struct Bad {
        void (*edit)(opal_prt_asset_desc*, std::vector<float>*);
        const char* needle;
        uint32_t id;
    } bad[] = {
        {[](opal_prt_asset_desc* x, std::vector<float>*) { x->header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC; }, "desc", OPAL_MESSAGE_WRONG_STRUCT_TYPE},
        {[](opal_prt_asset_desc* x, std::vector<float>*) { x->mesh.positions = nullptr; }, "desc->mesh.positions", OPAL_MESSAGE_NULL_ARGUMENT},
        {[](opal_prt_asset_desc* x, std::vector<float>*) { x->mesh.vertex_count = 0; }, "desc->mesh.vertex_count", OPAL_MESSAGE_PRT_ASSET_ELEMENT_COUNT},
        {[](opal_prt_asset_desc* x, std::vector<float>*) { x->transfer.order = 7; }, "desc->transfer.order", OPAL_MESSAGE_PRT_SH_ORDER},
        {[](opal_prt_asset_desc* x, std::vector<float>*) { x->transfer.channels = 2; }, "desc->transfer.channels", OPAL_MESSAGE_PRT_CHANNELS},
        {[](opal_prt_asset_desc* x, std::vector<float>*) { x->transfer.bounces = 2; }, "desc->transfer.bounces", OPAL_MESSAGE_PRT_BAKE_BOUNCES_NOT_INTERREFLECTED},
        {[](opal_prt_asset_desc* x, std::vector<float>*) { x->transfer.sample_layout = 1; }, "sample_layout", OPAL_MESSAGE_ENUM_OUT_OF_RANGE},
        {[](opal_prt_asset_desc* x, std::vector<float>*) { x->transfer.flags = 2; }, "desc->transfer.flags", OPAL_MESSAGE_PRT_UNKNOWN_FLAGS},
        {[](opal_prt_asset_desc* x, std::vector<float>*) { x->transfer.bounces = OPAL_PRT_BAKE_MAX_BOUNCES + 1; },
         "desc->transfer.bounces", OPAL_MESSAGE_PRT_BAKE_TOO_MANY_BOUNCES},
        {[](opal_prt_asset_desc* x, std::vector<float>*) { x->mesh.triangle_count = OPAL_PRT_ASSET_MAX_ELEMENTS + 1; },
         "desc->mesh.triangle_count", OPAL_MESSAGE_PRT_ASSET_ELEMENT_COUNT},
        {[](opal_prt_asset_desc* x, std::vector<float>*) { x->reserved = 1; }, "desc->reserved", OPAL_MESSAGE_RESERVED_NOT_ZERO},
        {[](opal_prt_asset_desc* x, std::vector<float>*) { x->probe_grid_count = 65; }, "probe_grid_count", OPAL_MESSAGE_PRT_ASSET_TOO_MANY_PROBE_GRIDS},
        {[](opal_prt_asset_desc* x, std::vector<float>* t) {
             (*t)[5] = NAN;
             x->transfer.coefficients = t->data();
         },
         "desc->transfer.coefficients[5]", OPAL_MESSAGE_NOT_FINITE},
    };
    for (const Bad& b : bad) {
        opal_prt_asset_desc x = d;
        std::vector<float> transfer = s.transfer;
        b.edit(&x, &transfer);
        EXPECT_EQ(opal_prt_asset_create(c.context, &x, &out), OPAL_ERROR_INVALID_ARGUMENT) << b.needle;
        EXPECT_EQ(opal_get_last_message_id(), b.id) << b.needle;
        EXPECT_NE(std::string(opal_get_last_error_message()).find(b.needle), std::string::npos)
            << b.needle << ": " << opal_get_last_error_message();
        EXPECT_EQ(out, nullptr);
    }
    // Index out of range, zero normal, albedo outside [0, 1], glossy inconsistencies.
    Source t = make_source(4, 4, 3, 3, false, true);
    t.indices[7] = 16;
    opal_prt_asset_desc x = desc_of(t);
    EXPECT_EQ(opal_prt_asset_create(c.context, &x, &out), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(opal_get_last_error_message()).find("triangle 2 corner 1"), std::string::npos);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_TRIANGLE_INDEX));
    t = make_source(4, 4, 3, 3, false, true);
    t.normals[3] = t.normals[4] = t.normals[5] = 0.0f;
    x = desc_of(t);
    EXPECT_EQ(opal_prt_asset_create(c.context, &x, &out), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(opal_get_last_error_message()).find("vertex 1 has a zero normal"), std::string::npos);
    t = make_source(4, 4, 3, 3, false, true);
    t.albedos[4] = 1.5f;
    x = desc_of(t);
    EXPECT_EQ(opal_prt_asset_create(c.context, &x, &out), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_ALBEDO));
    t = make_source(4, 4, 3, 3, false, true);
    t.glossy.cpca.sample_count = 3;
    x = desc_of(t);
    EXPECT_EQ(opal_prt_asset_create(c.context, &x, &out), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(opal_get_last_error_message()).find("sample_count"), std::string::npos);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_GLOSSY_SAMPLE_COUNT));
    t = make_source(4, 4, 3, 3, false, true);
    t.glossy.light_order = 3;  // dimension 16 no longer matches 1 x 2^2 x 3^2
    x = desc_of(t);
    EXPECT_EQ(opal_prt_asset_create(c.context, &x, &out), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(opal_get_last_error_message()).find("dimension"), std::string::npos);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_CPCA_DIMENSION));
    t = make_source(4, 4, 3, 3, false, true);
    t.glossy.cpca.cluster_count = t.vertex_count + 1;
    x = desc_of(t);
    EXPECT_EQ(opal_prt_asset_create(c.context, &x, &out), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_CPCA_CLUSTERS_ABOVE_SAMPLES))
        << opal_get_last_error_message();
    t = make_source(4, 4, 3, 3, false, true);
    t.glossy.lobe_parameter = -1.0f;
    x = desc_of(t);
    EXPECT_EQ(opal_prt_asset_create(c.context, &x, &out), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_GLOSSY_EXPONENT)) << opal_get_last_error_message();
    t = make_source(4, 4, 3, 3, false, true);
    t.cluster_ids[2] = 3;
    x = desc_of(t);
    EXPECT_EQ(opal_prt_asset_create(c.context, &x, &out), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(opal_get_last_error_message()).find("cluster_ids[2]"), std::string::npos);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_CPCA_CLUSTER_ID));

    // Save arguments.
    opal_prt_asset asset = nullptr;
    ASSERT_EQ(opal_prt_asset_create(c.context, &d, &asset), OPAL_OK);
    uint64_t size = 0;
    EXPECT_EQ(opal_prt_asset_save_memory(asset, nullptr, nullptr, 0, nullptr), OPAL_ERROR_INVALID_ARGUMENT);
    opal_prt_asset_save_desc sd = save_desc(3, 0, 0, 0);
    EXPECT_EQ(opal_prt_asset_save_memory(asset, &sd, nullptr, 0, &size), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(opal_get_last_error_message()).find("desc->position_bits"), std::string::npos);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_ASSET_QUANTISATION_BITS));
    sd = save_desc(0, 0, 0, 31);
    EXPECT_EQ(opal_prt_asset_save_memory(asset, &sd, nullptr, 0, &size), OPAL_ERROR_INVALID_ARGUMENT);
    ASSERT_EQ(opal_prt_asset_save_memory(asset, nullptr, nullptr, 0, &size), OPAL_OK);
    std::vector<uint8_t> small(size - 1, 0xAB);
    EXPECT_EQ(opal_prt_asset_save_memory(asset, nullptr, small.data(), small.size(), &size),
              OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL));
    EXPECT_TRUE(std::all_of(small.begin(), small.end(), [](uint8_t b) { return b == 0xAB; }));
    EXPECT_EQ(opal_prt_asset_save_file(asset, nullptr, nullptr), OPAL_ERROR_INVALID_ARGUMENT);
    opal_prt_asset_desc wrong;
    std::memset(&wrong, 0, sizeof wrong);
    wrong.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    wrong.header.size = sizeof wrong;
    EXPECT_EQ(opal_prt_asset_get_desc(asset, &wrong), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_prt_asset_load_memory(c.context, nullptr, 10, &out), OPAL_ERROR_INVALID_ARGUMENT);

    // The context refuses to die while an asset lives; a destroyed asset's handle is stale.
    EXPECT_EQ(opal_context_destroy(c.context), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_OBJECTS_STILL_ALIVE));
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_INVALID_HANDLE));
    EXPECT_EQ(opal_prt_asset_save_memory(asset, nullptr, nullptr, 0, &size), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_INVALID_HANDLE));
    EXPECT_EQ(opal_prt_asset_get_desc(asset, &d), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_INVALID_HANDLE));
}

// File sizes for the report: a UV sphere above a ground plane, ~10k vertices, baked SHADOWED at
// order 5 RGB (256 rays, albedo included so the channels differ), saved lossless and at 12 and
// 16 bits. Asserts only what must hold (quantised < lossless < raw, 12 < 16 bits) and prints the
// sizes and ratios against the raw floats (positions, normals, albedos, transfer; indices
// counted as raw uint32). Reproduce: opal_unit_tests --gtest_filter=PrtAsset.SizesOfABaked*
// Nearly constant data over many vertices compresses far better than the loaders'
// OPAL_PRT_ASSET_MAX_EXPANSION allows: saving pads such a block to the limit instead of
// refusing, the file loads, lossless data comes back bit-exact, and the padding is the minimum
// (the whole file stays within a few hundred bytes of decoded size / 4096 per block).
TEST(PrtAsset, NearlyConstantBlocksArePaddedToTheExpansionLimitAndLoad) {
    Context c;
    Source s;
    const uint32_t side = 200;
    s.vertex_count = side * side;
    s.order = 6;
    s.channels = 1;
    for (uint32_t j = 0; j < side; ++j)
        for (uint32_t i = 0; i < side; ++i) {
            const float p[3] = {float(i), float(j), 0.0f}, n[3] = {0.0f, 0.0f, 1.0f}, a[3] = {0.5f, 0.5f, 0.5f};
            s.positions.insert(s.positions.end(), p, p + 3);
            s.normals.insert(s.normals.end(), n, n + 3);
            s.albedos.insert(s.albedos.end(), a, a + 3);
        }
    for (uint32_t j = 0; j + 1 < side; ++j)
        for (uint32_t i = 0; i + 1 < side; ++i) {
            const uint32_t v = j * side + i, tri[6] = {v, v + 1, v + side + 1, v, v + side + 1, v + side};
            s.indices.insert(s.indices.end(), tri, tri + 6);
        }
    s.triangle_count = uint32_t(s.indices.size() / 3);
    s.transfer.assign(size_t(s.vertex_count) * 36, 0.25f);  // the same vector at every vertex
    opal_prt_asset_desc d = desc_of(s, true, 0);
    opal_prt_asset asset = nullptr;
    ASSERT_EQ(opal_prt_asset_create(c.context, &d, &asset), OPAL_OK) << opal_get_last_error_message();
    const opal_prt_asset_save_desc quantised = save_desc(16, 10, 8, 12);
    for (const opal_prt_asset_save_desc* options : {static_cast<const opal_prt_asset_save_desc*>(nullptr), &quantised}) {
        const std::vector<uint8_t> bytes = save(asset, options);
        ASSERT_FALSE(bytes.empty()) << opal_get_last_error_message();
        const uint64_t transfer_bytes = uint64_t(s.vertex_count) * 36 * 4;
        EXPECT_GE(bytes.size(), transfer_bytes / OPAL_PRT_ASSET_MAX_EXPANSION) << "the transfer block is padded";
        opal_prt_asset loaded = nullptr;
        ASSERT_EQ(opal_prt_asset_load_memory(c.context, bytes.data(), bytes.size(), &loaded), OPAL_OK)
            << opal_get_last_error_message();
        const opal_prt_asset_desc ld = get(loaded);
        ASSERT_EQ(ld.mesh.vertex_count, s.vertex_count);
        double worst = 0;
        for (size_t i = 0; i < s.transfer.size(); ++i)
            worst = std::max(worst, std::fabs(double(ld.transfer.coefficients[i]) - 0.25));
        if (!options) {
            EXPECT_EQ(worst, 0.0);
            EXPECT_TRUE(same_bits(ld.mesh.positions, s.positions.data(), s.positions.size()));
            EXPECT_EQ(std::memcmp(ld.mesh.indices, s.indices.data(), s.indices.size() * 4), 0);
        } else {
            EXPECT_LE(worst, 1e-6);  // a constant quantises exactly up to float rounding
        }
        EXPECT_EQ(save(loaded, options), bytes) << "a re-save of the load is identical";
        EXPECT_EQ(opal_prt_asset_destroy(loaded), OPAL_OK);
    }
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
}

TEST(PrtAsset, SizesOfABakedTenThousandVertexMeshAtOrder5Rgb) {
    Context c;
    std::vector<float> positions, normals, albedos;
    std::vector<uint32_t> indices;
    const uint32_t rings = 70, segments = 100;  // sphere: (rings + 1) * (segments + 1) vertices
    for (uint32_t r = 0; r <= rings; ++r)
        for (uint32_t s2 = 0; s2 <= segments; ++s2) {
            const double theta = 3.14159265358979 * r / rings, phi = 2 * 3.14159265358979 * s2 / segments;
            const float n[3] = {float(std::sin(theta) * std::cos(phi)), float(std::sin(theta) * std::sin(phi)),
                                float(std::cos(theta))};
            positions.insert(positions.end(), {n[0], n[1], n[2] + 1.2f});
            normals.insert(normals.end(), {n[0], n[1], n[2]});
            albedos.insert(albedos.end(), {0.8f, 0.5f + 0.3f * n[2], 0.3f});
        }
    for (uint32_t r = 0; r < rings; ++r)
        for (uint32_t s2 = 0; s2 < segments; ++s2) {
            const uint32_t a = r * (segments + 1) + s2, b = a + segments + 1;
            indices.insert(indices.end(), {a, b, a + 1, a + 1, b, b + 1});
        }
    const uint32_t base = uint32_t(positions.size() / 3), grid = 50;
    for (uint32_t j = 0; j < grid; ++j)
        for (uint32_t i = 0; i < grid; ++i) {
            positions.insert(positions.end(), {-4.0f + 8.0f * i / (grid - 1), -4.0f + 8.0f * j / (grid - 1), 0.0f});
            normals.insert(normals.end(), {0.0f, 0.0f, 1.0f});
            albedos.insert(albedos.end(), {0.6f, 0.6f, 0.6f});
        }
    for (uint32_t j = 0; j + 1 < grid; ++j)
        for (uint32_t i = 0; i + 1 < grid; ++i) {
            const uint32_t a = base + j * grid + i;
            indices.insert(indices.end(), {a, a + 1, a + grid + 1, a, a + grid + 1, a + grid});
        }
    const uint32_t vertex_count = uint32_t(positions.size() / 3), triangle_count = uint32_t(indices.size() / 3);
    const uint32_t order = 5;
    std::vector<float> transfer(size_t(vertex_count) * 3 * order * order);
    opal_prt_bake_desc bd;
    std::memset(&bd, 0, sizeof bd);
    bd.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    bd.header.size = sizeof bd;
    bd.positions = positions.data();
    bd.normals = normals.data();
    bd.albedos = albedos.data();
    bd.indices = indices.data();
    bd.vertex_count = vertex_count;
    bd.triangle_count = triangle_count;
    bd.order = order;
    bd.mode = OPAL_PRT_BAKE_MODE_SHADOWED;
    bd.rays_per_vertex = 256;
    bd.channels = 3;
    bd.flags = OPAL_PRT_BAKE_INCLUDE_ALBEDO;
    ASSERT_EQ(opal_prt_bake_diffuse(&bd, transfer.data(), transfer.size()), OPAL_OK) << opal_get_last_error_message();

    opal_prt_asset_desc d;
    std::memset(&d, 0, sizeof d);
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC;
    d.header.size = sizeof d;
    d.mesh = opal_prt_mesh_view{positions.data(), normals.data(), albedos.data(), indices.data(), vertex_count,
                                triangle_count};
    d.transfer = opal_prt_transfer_view{transfer.data(), order, 3, OPAL_PRT_BAKE_MODE_SHADOWED, 0, 0, 0};
    opal_prt_asset asset = nullptr;
    ASSERT_EQ(opal_prt_asset_create(c.context, &d, &asset), OPAL_OK);
    const double raw = 4.0 * (9.0 * vertex_count + transfer.size() + indices.size());
    const double raw_transfer = 4.0 * transfer.size();
    std::printf("mesh: %u vertices, %u triangles, order %u RGB; raw floats + indices %.0f bytes (transfer %.0f)\n",
                vertex_count, triangle_count, order, raw, raw_transfer);
    uint64_t sizes[3] = {0, 0, 0};
    const uint32_t bit_settings[3] = {0, 16, 12};
    for (int k = 0; k < 3; ++k) {
        const uint32_t b = bit_settings[k];
        const opal_prt_asset_save_desc sd = save_desc(b, b, b, b);
        sizes[k] = save(asset, &sd).size();
        std::printf("  %-9s %9llu bytes  ratio %.2f : 1\n", b == 0 ? "lossless" : (b == 16 ? "16-bit" : "12-bit"),
                    (unsigned long long)sizes[k], raw / double(sizes[k]));
        // The round trip still holds at this size.
        std::vector<uint8_t> bytes = save(asset, &sd);
        opal_prt_asset loaded = nullptr;
        ASSERT_EQ(opal_prt_asset_load_memory(c.context, bytes.data(), bytes.size(), &loaded), OPAL_OK);
        if (b == 0) {
            EXPECT_TRUE(same_bits(get(loaded).transfer.coefficients, transfer.data(), transfer.size()));
        }
        EXPECT_EQ(opal_prt_asset_destroy(loaded), OPAL_OK);
    }
    EXPECT_LT(double(sizes[0]), raw);
    EXPECT_LT(sizes[1], sizes[0]);
    EXPECT_LT(sizes[2], sizes[1]);
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
}

}  // namespace
