// Glossy transfer matrices; see glossy.h and "GLOSSY TRANSFER" in opal_prt.h. Shares the
// diffuse baker's vertex frames, directions, random streams, Embree scene and thread pool.
#include "prt/glossy/glossy.h"

#include "prt/sh/sh.h"

#include <atomic>
#include <cmath>

namespace opal::prt::glossy {

namespace sh = opal::prt::sh;

namespace {

// Forwards a sub-bake's progress into [base, base + share] of the whole.
struct ScaledProgress {
    bake::ProgressFn progress;
    void* user_data;
    double base, share;
    static uint32_t forward(float fraction, void* self) {
        auto* s = static_cast<ScaledProgress*>(self);
        return s->progress(float(s->base + s->share * double(fraction)), s->user_data);
    }
};

}  // namespace

bake::Status bake_glossy(const bake::Mesh& mesh, const Settings& settings, std::vector<double>* out,
                         const char** error) {
    const uint32_t vertex_count = mesh.vertex_count;
    const int n2 = settings.light_order * settings.light_order;
    const int m2 = settings.transfer_order * settings.transfer_order;
    const int channels = settings.channels;
    const size_t matrix = size_t(m2) * size_t(n2);
    const size_t stride = size_t(channels) * matrix;
    const uint32_t rays = settings.rays_per_vertex;
    const uint32_t strata = bake::hemisphere_strata(rays);
    const double weight = 2.0 * 3.14159265358979323846 / double(rays);
    const uint32_t bounces = settings.mode == bake::Mode::Interreflected ? settings.bounces : 0;
    // Work: B diffuse passes (the hit points' transfer) + this bake's pass.
    const double diffuse_share = double(bounces) / double(bounces + 1);
    std::atomic<bool> cancel{false};

    if (settings.progress && settings.progress(0.0f, settings.progress_user_data) != 0) return bake::Status::Cancelled;

    // The hit points' diffuse exit radiance per unit light: B - 1 bounces, albedo included.
    std::vector<double> diffuse;
    if (bounces > 0) {
        bake::Settings d;
        d.order = settings.light_order;
        d.mode = bounces == 1 ? bake::Mode::Shadowed : bake::Mode::Interreflected;
        d.rays_per_vertex = rays;
        d.bounces = bounces - 1;
        d.seed = settings.seed;
        d.thread_count = settings.thread_count;
        d.channels = channels;
        d.include_albedo = true;
        ScaledProgress scaled{settings.progress, settings.progress_user_data, 0.0, diffuse_share};
        if (settings.progress) {
            d.progress = &ScaledProgress::forward;
            d.progress_user_data = &scaled;
        }
        const bake::Status status = bake::bake_diffuse(mesh, d, &diffuse, error);
        if (status != bake::Status::Ok) return status;
    }

    const std::vector<bake::Vertex> vertices = bake::prepare_vertices(mesh);
    bake::Embree rt;
    if (settings.mode != bake::Mode::Unshadowed &&
        !bake::build_scene(mesh.positions, vertex_count, mesh.indices, mesh.triangle_count, &rt, error))
        return bake::Status::EmbreeFailed;

    double lobe[sh::kMaxOrder] = {};
    if (settings.apply_lobe) lobe_factors(settings.transfer_order, settings.exponent, lobe);

    std::vector<double> result(size_t(vertex_count) * stride);
    const size_t diffuse_stride = size_t(channels) * size_t(n2);
    auto pass = [&](uint32_t first, uint32_t last) {
        double y[sh::kMaxCoefficients];
        std::vector<double> direct(matrix), bounce(bounces > 0 ? stride : 0);
        std::vector<double> gathered(diffuse_stride);
        for (uint32_t v = first; v < last; ++v) {
            const bake::Vertex& x = vertices[v];
            bake::Random random = bake::vertex_stream(settings.seed, v);  // the diffuse bake's directions
            std::fill(direct.begin(), direct.end(), 0.0);
            std::fill(bounce.begin(), bounce.end(), 0.0);
            const float origin[3] = {float(x.origin[0]), float(x.origin[1]), float(x.origin[2])};
            for (uint32_t j = 0; j < rays; ++j) {
                double s[3];
                bake::sample_direction(x, j, strata, random, s);
                sh::evaluate(settings.light_order, s[0], s[1], s[2], y);
                bool visible = true;
                uint32_t primitive = 0;
                double bary[3];
                if (bounces > 0)
                    visible = !bake::first_hit(rt, origin, s, &primitive, bary);
                else if (settings.mode != bake::Mode::Unshadowed)
                    visible = bake::escapes(rt, origin, s);
                if (visible) {
                    for (int r = 0; r < m2; ++r) {
                        double* row = direct.data() + size_t(r) * n2;
                        const double yr = y[r];
                        for (int i = 0; i < n2; ++i) row[i] += yr * y[i];
                    }
                } else if (bounces > 0) {
                    const uint32_t* tri = mesh.indices + 3 * size_t(primitive);
                    std::fill(gathered.begin(), gathered.end(), 0.0);
                    for (int corner = 0; corner < 3; ++corner) {
                        const double* src = diffuse.data() + size_t(tri[corner]) * diffuse_stride;
                        for (size_t e = 0; e < diffuse_stride; ++e) gathered[e] += bary[corner] * src[e];
                    }
                    for (int c = 0; c < channels; ++c)
                        for (int r = 0; r < m2; ++r) {
                            double* row = bounce.data() + size_t(c) * matrix + size_t(r) * n2;
                            const double* g = gathered.data() + size_t(c) * n2;
                            const double yr = y[r];
                            for (int i = 0; i < n2; ++i) row[i] += yr * g[i];
                        }
                }
            }
            double* dst = result.data() + size_t(v) * stride;
            for (int c = 0; c < channels; ++c)
                for (int r = 0; r < m2; ++r) {
                    const double g = settings.apply_lobe ? lobe[int(std::sqrt(double(r)) + 1e-9)] : 1.0;
                    for (int i = 0; i < n2; ++i) {
                        const size_t e = size_t(r) * n2 + size_t(i);
                        double value = direct[e];
                        if (bounces > 0) value += bounce[size_t(c) * matrix + e];
                        dst[size_t(c) * matrix + e] = g * (weight * value);
                    }
                }
        }
    };
    if (!bake::parallel_chunks(vertex_count, settings.thread_count, settings.progress, settings.progress_user_data,
                               double(bounces) * double(vertex_count), double(bounces + 1) * double(vertex_count),
                               cancel, pass))
        return bake::Status::Cancelled;
    if (settings.progress && settings.progress(1.0f, settings.progress_user_data) != 0) return bake::Status::Cancelled;
    out->swap(result);
    return bake::Status::Ok;
}

}  // namespace opal::prt::glossy
