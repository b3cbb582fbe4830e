// Writes the fuzz seed corpus (tests/fuzz/corpus/): small valid .opalprt files covering every
// block and option (lossless and quantised, mono and RGB, with and without albedo, CPCA and
// probe grids) and a few broken ones (truncated, wrong version, flipped byte). Run
//   build/release/tests/fuzz/opalprt_make_corpus tests/fuzz/corpus
// after a format change and commit the result. Deterministic (fixed values, no randomness).
#include "opalprt_checksums.h"
#include "prt/asset/asset.h"

#include <cmath>
#include <cstdio>
#include <memory_resource>
#include <string>
#include <vector>

namespace asset = opal::prt::asset;

namespace {

// A (nx x ny) grid with smooth transfer values.
void fill(asset::Data* d, uint32_t nx, uint32_t ny, uint32_t order, uint32_t channels, bool albedo, bool glossy,
          uint32_t grids) {
    d->vertex_count = nx * ny;
    for (uint32_t j = 0; j < ny; ++j)
        for (uint32_t i = 0; i < nx; ++i) {
            const float x = float(i) / float(nx - 1), y = float(j) / float(ny - 1);
            d->positions.insert(d->positions.end(), {x, y, 0.1f * std::sin(4.0f * x)});
            d->normals.insert(d->normals.end(), {0.0f, 0.0f, 1.0f});
            if (albedo) d->albedos.insert(d->albedos.end(), {x, y, 0.5f});
        }
    d->has_albedo = albedo;
    for (uint32_t j = 0; j + 1 < ny; ++j)
        for (uint32_t i = 0; i + 1 < nx; ++i) {
            const uint32_t a = j * nx + i;
            d->indices.insert(d->indices.end(), {a, a + 1, a + nx + 1, a, a + nx + 1, a + nx});
        }
    d->triangle_count = uint32_t(d->indices.size() / 3);
    d->order = order;
    d->channels = channels;
    d->mode = OPAL_PRT_BAKE_MODE_INTERREFLECTED;
    d->bounces = 2;
    d->flags = OPAL_PRT_TRANSFER_ALBEDO_FACTORED;
    for (uint32_t v = 0; v < d->vertex_count; ++v)
        for (uint32_t e = 0; e < channels * order * order; ++e)
            d->transfer.push_back(std::cos(0.3f * float(v) + 0.7f * float(e)) / float(1 + e));
    if (glossy) {
        d->has_glossy = true;
        d->light_order = 2;
        d->transferred_order = 2;
        d->glossy_channels = 1;
        d->lobe_parameter = 16.0f;
        d->glossy_flags = OPAL_PRT_GLOSSY_APPLY_LOBE;
        d->dimension = 16;
        d->cluster_count = 2;
        d->pca_count = 1;
        for (uint32_t e = 0; e < 2 * 16; ++e) d->means.push_back(0.1f * float(e));
        for (uint32_t e = 0; e < 2 * 16; ++e) d->bases.push_back(e % 5 == 0 ? 0.5f : 0.0f);
        for (uint32_t v = 0; v < d->vertex_count; ++v) {
            d->cluster_ids.push_back(v % 2);
            d->weights.push_back(0.01f * float(v));
        }
    }
    for (uint32_t g = 0; g < grids; ++g) {
        opal_prt_probe_grid_info info{{0.0f, 0.0f, float(g)}, {1.0f, 0.5f, 0.25f}, {2, 1, 2}, 2};
        d->grid_infos.push_back(info);
        d->grid_offsets.push_back(d->grid_vectors.size());
        for (uint32_t e = 0; e < 4 * 4; ++e) d->grid_vectors.push_back(3.5f - 0.1f * float(e + g));
    }
}

bool write(const std::string& path, const std::vector<uint8_t>& bytes) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return false;
    const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    return std::fclose(f) == 0 && ok;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: opalprt_make_corpus DIRECTORY\n");
        return 2;
    }
    const std::string dir = argv[1];
    struct Variant {
        const char* name;
        uint32_t nx, ny, order, channels;
        bool albedo, glossy;
        uint32_t grids;
        asset::SaveOptions options;
    } variants[] = {
        {"valid_lossless_rgb_full", 3, 3, 2, 3, true, true, 2, {0, 0, 0, 0}},
        {"valid_lossless_mono_bare", 2, 2, 2, 1, false, false, 0, {0, 0, 0, 0}},
        {"valid_quantised_12", 4, 3, 3, 3, true, false, 1, {12, 12, 12, 12}},
        {"valid_quantised_mixed", 3, 2, 2, 1, true, true, 0, {16, 8, 0, 4}},
        {"valid_lossless_order6", 2, 2, 6, 1, false, false, 0, {0, 0, 0, 0}},
    };
    std::vector<uint8_t> first;
    for (const Variant& v : variants) {
        asset::Data d(std::pmr::new_delete_resource());
        fill(&d, v.nx, v.ny, v.order, v.channels, v.albedo, v.glossy, v.grids);
        std::vector<uint8_t> bytes;
        asset::Message message;
        if (asset::encode(d, v.options, &bytes, &message) != asset::Status::Ok) {
            std::fprintf(stderr, "%s: %s\n", v.name, message.text);
            return 1;
        }
        if (first.empty()) first = bytes;
        if (!write(dir + "/" + v.name + ".opalprt", bytes)) return 1;
    }
    // Broken seeds: truncated inside the MESH block, a wrong version with a valid CRC, a flipped
    // payload byte with valid CRCs, an empty file.
    std::vector<uint8_t> broken(first.begin(), first.begin() + first.size() / 3);
    if (!write(dir + "/broken_truncated.opalprt", broken)) return 1;
    broken = first;
    opalprt_test::write_u32(&broken[8], 2);
    opalprt_test::fix_checksums(&broken);
    if (!write(dir + "/broken_version2.opalprt", broken)) return 1;
    broken = first;
    broken[64 + 24 + 16 + 20] ^= 0x40;  // inside the MESH block's Draco stream
    opalprt_test::fix_checksums(&broken);
    if (!write(dir + "/broken_draco_flip.opalprt", broken)) return 1;
    if (!write(dir + "/broken_empty.opalprt", {})) return 1;
    std::printf("wrote %zu files to %s\n", sizeof variants / sizeof variants[0] + 4, dir.c_str());
    return 0;
}
