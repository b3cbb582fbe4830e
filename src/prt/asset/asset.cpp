// The asset's contents: validation shared by opal_prt_asset_create and the loader, copying in,
// and the views handed back by opal_prt_asset_get_desc.
#include "prt/asset/asset.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace opal::prt::asset {

void Message::set(const char* format, ...) {
    va_list args;
    va_start(args, format);
    std::vsnprintf(text, sizeof text, format, args);
    va_end(args);
}

bool Message::fail(uint32_t message_id, const char* format, ...) {
    id = message_id;
    va_list args;
    va_start(args, format);
    std::vsnprintf(text, sizeof text, format, args);
    va_end(args);
    return false;
}

uint32_t crc32(const uint8_t* bytes, size_t size) {
    static const struct Table {
        uint32_t entry[256];
        Table() {
            for (uint32_t i = 0; i < 256; ++i) {
                uint32_t c = i;
                for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
                entry[i] = c;
            }
        }
    } table;
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < size; ++i) c = table.entry[(c ^ bytes[i]) & 0xFF] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

namespace {

bool finite_all(const float* values, uint64_t count, const char* prefix, const char* name, Message* m) {
    for (uint64_t e = 0; e < count; ++e)
        if (!std::isfinite(values[e])) {
            return m->fail(OPAL_MESSAGE_NOT_FINITE, "%s%s[%llu] is %g; it must be finite", prefix, name,
                           (unsigned long long)e, double(values[e]));
        }
    return true;
}

bool check_order(uint32_t order, const char* prefix, const char* name, Message* m) {
    if (order >= OPAL_SH_MIN_ORDER && order <= OPAL_SH_MAX_ORDER) return true;
    return m->fail(OPAL_MESSAGE_PRT_SH_ORDER, "%s%s is %u; it must be %d..%d", prefix, name, order, OPAL_SH_MIN_ORDER,
                   OPAL_SH_MAX_ORDER);
}

bool null_pointer(const char* prefix, const char* name, Message* m) {
    return m->fail(OPAL_MESSAGE_NULL_ARGUMENT, "%s%s must not be NULL", prefix, name);
}

}  // namespace

bool validate(const opal_prt_asset_desc& d, const char* p, Message* m) {
    const opal_prt_mesh_view& mesh = d.mesh;
    if (!mesh.positions) return null_pointer(p, "mesh.positions", m);
    if (!mesh.normals) return null_pointer(p, "mesh.normals", m);
    if (!mesh.indices) return null_pointer(p, "mesh.indices", m);
    if (mesh.vertex_count == 0 || mesh.vertex_count > OPAL_PRT_ASSET_MAX_ELEMENTS) {
        m->fail(OPAL_MESSAGE_PRT_ASSET_ELEMENT_COUNT, "%smesh.vertex_count is %u; it must be 1..%d", p, mesh.vertex_count, OPAL_PRT_ASSET_MAX_ELEMENTS);
        return false;
    }
    if (mesh.triangle_count == 0 || mesh.triangle_count > OPAL_PRT_ASSET_MAX_ELEMENTS) {
        m->fail(OPAL_MESSAGE_PRT_ASSET_ELEMENT_COUNT, "%smesh.triangle_count is %u; it must be 1..%d", p, mesh.triangle_count, OPAL_PRT_ASSET_MAX_ELEMENTS);
        return false;
    }
    const uint64_t n = mesh.vertex_count;
    if (!finite_all(mesh.positions, 3 * n, p, "mesh.positions", m)) return false;
    if (!finite_all(mesh.normals, 3 * n, p, "mesh.normals", m)) return false;
    for (uint64_t v = 0; v < n; ++v) {
        const float* nv = mesh.normals + 3 * v;
        if (nv[0] == 0.0f && nv[1] == 0.0f && nv[2] == 0.0f) {
            m->fail(OPAL_MESSAGE_ZERO_SIZE, "%smesh.normals: vertex %llu has a zero normal", p, (unsigned long long)v);
            return false;
        }
    }
    if (mesh.albedos) {
        if (!finite_all(mesh.albedos, 3 * n, p, "mesh.albedos", m)) return false;
        for (uint64_t e = 0; e < 3 * n; ++e)
            if (mesh.albedos[e] < 0.0f || mesh.albedos[e] > 1.0f) {
                m->fail(OPAL_MESSAGE_PRT_ALBEDO, "%smesh.albedos[%llu] (vertex %llu) is %g; albedo must be in [0, 1]", p, (unsigned long long)e,
                        (unsigned long long)(e / 3), double(mesh.albedos[e]));
                return false;
            }
    }
    for (uint64_t t = 0; t < mesh.triangle_count; ++t)
        for (int c = 0; c < 3; ++c) {
            const uint32_t index = mesh.indices[3 * t + c];
            if (index >= mesh.vertex_count) {
                m->fail(OPAL_MESSAGE_PRT_TRIANGLE_INDEX, "%smesh.indices: triangle %llu corner %d is %u; it must be < mesh.vertex_count %u", p,
                        (unsigned long long)t, c, index, mesh.vertex_count);
                return false;
            }
        }

    const opal_prt_transfer_view& tr = d.transfer;
    if (!tr.coefficients) return null_pointer(p, "transfer.coefficients", m);
    if (!check_order(tr.order, p, "transfer.order", m)) return false;
    if (tr.channels != 1 && tr.channels != 3) {
        m->fail(OPAL_MESSAGE_PRT_CHANNELS, "%stransfer.channels is %u; it must be 1 or 3", p, tr.channels);
        return false;
    }
    if (tr.mode > OPAL_PRT_BAKE_MODE_INTERREFLECTED) {
        m->fail(OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "%stransfer.mode is %u; it must be an opal_prt_bake_mode (0..2)", p, tr.mode);
        return false;
    }
    if (tr.bounces > OPAL_PRT_BAKE_MAX_BOUNCES || (tr.mode != OPAL_PRT_BAKE_MODE_INTERREFLECTED && tr.bounces != 0)) {
        m->fail(tr.bounces > OPAL_PRT_BAKE_MAX_BOUNCES ? OPAL_MESSAGE_PRT_BAKE_TOO_MANY_BOUNCES : OPAL_MESSAGE_PRT_BAKE_BOUNCES_NOT_INTERREFLECTED,
                "%stransfer.bounces is %u; it must be 0..%d, and 0 unless transfer.mode is INTERREFLECTED", p,
                tr.bounces, OPAL_PRT_BAKE_MAX_BOUNCES);
        return false;
    }
    if ((tr.flags & ~uint32_t(OPAL_PRT_TRANSFER_ALBEDO_FACTORED)) != 0) {
        m->fail(OPAL_MESSAGE_PRT_UNKNOWN_FLAGS, "%stransfer.flags is 0x%x; only OPAL_PRT_TRANSFER_ALBEDO_FACTORED is defined", p, tr.flags);
        return false;
    }
    if (tr.sample_layout != OPAL_PRT_SAMPLE_LAYOUT_PER_VERTEX) {
        m->fail(OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "%stransfer.sample_layout is %u; it must be OPAL_PRT_SAMPLE_LAYOUT_PER_VERTEX (0)", p,
                tr.sample_layout);
        return false;
    }
    if (!finite_all(tr.coefficients, n * tr.channels * tr.order * tr.order, p, "transfer.coefficients", m))
        return false;

    if (d.glossy) {
        const opal_prt_glossy_view& g = *d.glossy;
        const opal_prt_cpca_view& c = g.cpca;
        if (!check_order(g.light_order, p, "glossy->light_order", m)) return false;
        if (!check_order(g.transferred_order, p, "glossy->transferred_order", m)) return false;
        if (g.channels != 1 && g.channels != 3) {
            m->fail(OPAL_MESSAGE_PRT_CHANNELS, "%sglossy->channels is %u; it must be 1 or 3", p, g.channels);
            return false;
        }
        if (!std::isfinite(g.lobe_parameter) || g.lobe_parameter < 0.0f) {
            m->fail(std::isfinite(g.lobe_parameter) ? uint32_t(OPAL_MESSAGE_PRT_GLOSSY_EXPONENT) : uint32_t(OPAL_MESSAGE_NOT_FINITE),
                    "%sglossy->lobe_parameter is %g; it must be finite and >= 0", p, double(g.lobe_parameter));
            return false;
        }
        if ((g.flags & ~uint32_t(OPAL_PRT_GLOSSY_APPLY_LOBE)) != 0 || g.reserved != 0) {
            m->fail(g.reserved != 0 ? uint32_t(OPAL_MESSAGE_RESERVED_NOT_ZERO) : uint32_t(OPAL_MESSAGE_PRT_UNKNOWN_FLAGS),
                    "%sglossy->flags is 0x%x and glossy->reserved %u; only OPAL_PRT_GLOSSY_APPLY_LOBE is defined and "
                    "reserved must be 0",
                    p, g.flags, g.reserved);
            return false;
        }
        const uint32_t dimension = g.channels * g.transferred_order * g.transferred_order * g.light_order * g.light_order;
        if (c.dimension != dimension) {
            m->fail(OPAL_MESSAGE_PRT_CPCA_DIMENSION, "%sglossy->cpca.dimension is %u; channels %u x transferred_order %u^2 x light_order %u^2 = %u", p,
                    c.dimension, g.channels, g.transferred_order, g.light_order, dimension);
            return false;
        }
        if (c.sample_count != mesh.vertex_count) {
            m->fail(OPAL_MESSAGE_PRT_GLOSSY_SAMPLE_COUNT, "%sglossy->cpca.sample_count is %u; it must equal mesh.vertex_count %u", p, c.sample_count,
                    mesh.vertex_count);
            return false;
        }
        if (c.cluster_count == 0 || c.cluster_count > c.sample_count) {
            m->fail(c.cluster_count == 0 ? uint32_t(OPAL_MESSAGE_ZERO_SIZE) : uint32_t(OPAL_MESSAGE_PRT_CPCA_CLUSTERS_ABOVE_SAMPLES),
                    "%sglossy->cpca.cluster_count is %u; it must be 1..sample_count (%u)", p, c.cluster_count,
                    c.sample_count);
            return false;
        }
        if (c.pca_count > c.dimension) {
            m->fail(OPAL_MESSAGE_PRT_CPCA_PCA_COUNT, "%sglossy->cpca.pca_count is %u; it must be <= dimension %u", p, c.pca_count, c.dimension);
            return false;
        }
        if (!c.means) return null_pointer(p, "glossy->cpca.means", m);
        if (!c.cluster_ids) return null_pointer(p, "glossy->cpca.cluster_ids", m);
        if (c.pca_count > 0 && !c.bases) return null_pointer(p, "glossy->cpca.bases", m);
        if (c.pca_count > 0 && !c.weights) return null_pointer(p, "glossy->cpca.weights", m);
        if (!finite_all(c.means, uint64_t(c.cluster_count) * c.dimension, p, "glossy->cpca.means", m)) return false;
        if (c.pca_count > 0) {
            if (!finite_all(c.bases, uint64_t(c.cluster_count) * c.pca_count * c.dimension, p, "glossy->cpca.bases", m))
                return false;
            if (!finite_all(c.weights, uint64_t(c.sample_count) * c.pca_count, p, "glossy->cpca.weights", m))
                return false;
        }
        for (uint32_t s = 0; s < c.sample_count; ++s)
            if (c.cluster_ids[s] >= c.cluster_count) {
                m->fail(OPAL_MESSAGE_PRT_CPCA_CLUSTER_ID, "%sglossy->cpca.cluster_ids[%u] is %u; it must be < cluster_count %u", p, s, c.cluster_ids[s],
                        c.cluster_count);
                return false;
            }
    }

    if (d.probe_grid_count > OPAL_PRT_ASSET_MAX_PROBE_GRIDS) {
        m->fail(OPAL_MESSAGE_PRT_ASSET_TOO_MANY_PROBE_GRIDS, "%sprobe_grid_count is %u; it must be at most %d", p, d.probe_grid_count, OPAL_PRT_ASSET_MAX_PROBE_GRIDS);
        return false;
    }
    if (d.probe_grid_count > 0 && !d.probe_grids) return null_pointer(p, "probe_grids", m);
    for (uint32_t gi = 0; gi < d.probe_grid_count; ++gi) {
        const opal_prt_probe_grid_view& g = d.probe_grids[gi];
        char name[64];
        std::snprintf(name, sizeof name, "probe_grids[%u]", gi);
        for (int a = 0; a < 3; ++a) {
            if (!std::isfinite(g.info.origin[a]) || !std::isfinite(g.info.cell_size[a]) || !(g.info.cell_size[a] > 0.0f)) {
                m->fail(std::isfinite(g.info.origin[a]) && std::isfinite(g.info.cell_size[a]) ? uint32_t(OPAL_MESSAGE_PRT_PROBE_CELL_SIZE) : uint32_t(OPAL_MESSAGE_NOT_FINITE),
                        "%s%s.info: axis %d has origin %g and cell_size %g; both must be finite and cell_size > 0", p,
                        name, a, double(g.info.origin[a]), double(g.info.cell_size[a]));
                return false;
            }
            if (g.info.count[a] == 0) {
                m->fail(OPAL_MESSAGE_ZERO_SIZE, "%s%s.info.count[%d] is 0; it must be >= 1", p, name, a);
                return false;
            }
        }
        const uint64_t nodes = uint64_t(g.info.count[0]) * g.info.count[1] * g.info.count[2];
        if (nodes > OPAL_PRT_PROBE_MAX_NODES) {
            m->fail(OPAL_MESSAGE_PRT_PROBE_GRID_TOO_LARGE, "%s%s.info has %llu nodes; at most %d are allowed", p, name, (unsigned long long)nodes,
                    OPAL_PRT_PROBE_MAX_NODES);
            return false;
        }
        char field[80];
        std::snprintf(field, sizeof field, "%s.info.order", name);
        if (!check_order(g.info.order, p, field, m)) return false;
        std::snprintf(field, sizeof field, "%s.vectors", name);
        if (!g.vectors) return null_pointer(p, field, m);
        if (!finite_all(g.vectors, nodes * g.info.order * g.info.order, p, field, m)) return false;
    }
    if (d.reserved != 0) {
        m->fail(OPAL_MESSAGE_RESERVED_NOT_ZERO, "%sreserved is %u; it must be 0", p, d.reserved);
        return false;
    }
    return true;
}

void copy_from(const opal_prt_asset_desc& d, Data* out) {
    const uint64_t n = d.mesh.vertex_count;
    out->vertex_count = d.mesh.vertex_count;
    out->triangle_count = d.mesh.triangle_count;
    out->positions.assign(d.mesh.positions, d.mesh.positions + 3 * n);
    out->normals.resize(3 * n);
    for (uint64_t v = 0; v < n; ++v) {
        const float* in = d.mesh.normals + 3 * v;
        const double length = std::sqrt(double(in[0]) * in[0] + double(in[1]) * in[1] + double(in[2]) * in[2]);
        for (int a = 0; a < 3; ++a) out->normals[3 * v + a] = float(double(in[a]) / length);
    }
    out->has_albedo = d.mesh.albedos != nullptr;
    if (out->has_albedo) out->albedos.assign(d.mesh.albedos, d.mesh.albedos + 3 * n);
    out->indices.assign(d.mesh.indices, d.mesh.indices + 3 * uint64_t(d.mesh.triangle_count));

    const opal_prt_transfer_view& tr = d.transfer;
    out->order = tr.order;
    out->channels = tr.channels;
    out->mode = tr.mode;
    out->bounces = tr.bounces;
    out->flags = tr.flags;
    out->sample_layout = tr.sample_layout;
    out->transfer.assign(tr.coefficients, tr.coefficients + n * tr.channels * tr.order * tr.order);

    out->has_glossy = d.glossy != nullptr;
    if (d.glossy) {
        const opal_prt_glossy_view& g = *d.glossy;
        const opal_prt_cpca_view& c = g.cpca;
        out->light_order = g.light_order;
        out->transferred_order = g.transferred_order;
        out->glossy_channels = g.channels;
        out->lobe_parameter = g.lobe_parameter;
        out->glossy_flags = g.flags;
        out->dimension = c.dimension;
        out->cluster_count = c.cluster_count;
        out->pca_count = c.pca_count;
        out->means.assign(c.means, c.means + uint64_t(c.cluster_count) * c.dimension);
        out->cluster_ids.assign(c.cluster_ids, c.cluster_ids + c.sample_count);
        if (c.pca_count > 0) {
            out->bases.assign(c.bases, c.bases + uint64_t(c.cluster_count) * c.pca_count * c.dimension);
            out->weights.assign(c.weights, c.weights + uint64_t(c.sample_count) * c.pca_count);
        }
    }

    for (uint32_t gi = 0; gi < d.probe_grid_count; ++gi) {
        const opal_prt_probe_grid_view& g = d.probe_grids[gi];
        const uint64_t floats = uint64_t(g.info.count[0]) * g.info.count[1] * g.info.count[2] * g.info.order * g.info.order;
        out->grid_infos.push_back(g.info);
        out->grid_offsets.push_back(out->grid_vectors.size());
        out->grid_vectors.insert(out->grid_vectors.end(), g.vectors, g.vectors + floats);
    }
}

void describe(const Data& data, opal_prt_glossy_view* glossy, opal_prt_probe_grid_view* grids,
              opal_prt_asset_desc* out) {
    const opal_struct_header header = out->header;
    *out = opal_prt_asset_desc{};
    out->header.type = header.type;
    out->header.size = header.size;
    out->header.next = nullptr;
    out->mesh.positions = data.positions.data();
    out->mesh.normals = data.normals.data();
    out->mesh.albedos = data.has_albedo ? data.albedos.data() : nullptr;
    out->mesh.indices = data.indices.data();
    out->mesh.vertex_count = data.vertex_count;
    out->mesh.triangle_count = data.triangle_count;
    out->transfer.coefficients = data.transfer.data();
    out->transfer.order = data.order;
    out->transfer.channels = data.channels;
    out->transfer.mode = data.mode;
    out->transfer.bounces = data.bounces;
    out->transfer.flags = data.flags;
    out->transfer.sample_layout = data.sample_layout;
    if (data.has_glossy) {
        *glossy = opal_prt_glossy_view{};
        glossy->cpca.dimension = data.dimension;
        glossy->cpca.cluster_count = data.cluster_count;
        glossy->cpca.pca_count = data.pca_count;
        glossy->cpca.sample_count = data.vertex_count;
        glossy->cpca.means = data.means.data();
        glossy->cpca.bases = data.pca_count > 0 ? data.bases.data() : nullptr;
        glossy->cpca.cluster_ids = data.cluster_ids.data();
        glossy->cpca.weights = data.pca_count > 0 ? data.weights.data() : nullptr;
        glossy->light_order = data.light_order;
        glossy->transferred_order = data.transferred_order;
        glossy->channels = data.glossy_channels;
        glossy->lobe_parameter = data.lobe_parameter;
        glossy->flags = data.glossy_flags;
        out->glossy = glossy;
    }
    for (size_t g = 0; g < data.grid_infos.size(); ++g)
        grids[g] = opal_prt_probe_grid_view{data.grid_infos[g], data.grid_vectors.data() + data.grid_offsets[g]};
    out->probe_grids = data.grid_infos.empty() ? nullptr : grids;
    out->probe_grid_count = uint32_t(data.grid_infos.size());
}

}  // namespace opal::prt::asset
