// Probe-grid visibility baking and trilinear sampling; see probes.h and opal_prt.h.
#include "prt/probes/probes.h"

#include "prt/sh/sh.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace opal::prt::probes {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Sample j of N: a jittered k x k grid over (z in [-1, 1], phi) for j < k*k, plain uniform
// beyond; every direction is uniform on the sphere on its own.
void sphere_direction(uint32_t j, uint32_t k, bake::Random& random, double out[3]) {
    const double xi1 = random.uniform(), xi2 = random.uniform();
    double u1 = xi1, u2 = xi2;
    if (j < k * k) {
        u1 = (double(j / k) + xi1) / double(k);
        u2 = (double(j % k) + xi2) / double(k);
    }
    const double z = 2.0 * u1 - 1.0;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = 2.0 * kPi * u2;
    out[0] = r * std::cos(phi);
    out[1] = r * std::sin(phi);
    out[2] = z;
}

}  // namespace

bake::Status bake_probes(const Scene& scene, const Grid& grid, const Settings& settings, std::vector<double>* out,
                         const char** error) {
    const int n2 = grid.order * grid.order;
    const uint32_t nodes = uint32_t(grid.nodes());  // <= OPAL_PRT_PROBE_MAX_NODES (checked by the ABI)
    const uint32_t rays = settings.rays_per_probe;
    const uint32_t k = uint32_t(std::sqrt(double(rays)));
    const uint32_t strata = (k + 1) * (k + 1) <= rays ? k + 1 : k;  // guard sqrt rounding
    const double weight = 4.0 * kPi / double(rays);
    std::atomic<bool> cancel{false};

    if (settings.progress && settings.progress(0.0f, settings.progress_user_data) != 0)
        return bake::Status::Cancelled;

    bake::Embree rt;
    const bool traced = scene.triangle_count > 0;
    if (traced && !bake::build_scene(scene.positions, scene.vertex_count, scene.indices, scene.triangle_count, &rt,
                                     error))
        return bake::Status::EmbreeFailed;

    std::vector<double> result(size_t(nodes) * size_t(n2));
    auto pass = [&](uint32_t first, uint32_t last) {
        double y[sh::kMaxCoefficients];
        for (uint32_t node = first; node < last; ++node) {
            const uint32_t x = node % grid.count[0];
            const uint32_t yz = node / grid.count[0];
            const uint32_t index[3] = {x, yz % grid.count[1], yz / grid.count[1]};
            float origin[3];
            for (int a = 0; a < 3; ++a) origin[a] = float(grid.origin[a] + double(index[a]) * grid.cell_size[a]);
            bake::Random random = bake::vertex_stream(settings.seed, node);
            double sum[sh::kMaxCoefficients] = {};
            for (uint32_t j = 0; j < rays; ++j) {
                double s[3];
                sphere_direction(j, strata, random, s);
                if (traced && !bake::escapes(rt, origin, s)) continue;
                sh::evaluate(grid.order, s[0], s[1], s[2], y);
                for (int i = 0; i < n2; ++i) sum[i] += y[i];
            }
            for (int i = 0; i < n2; ++i) result[size_t(node) * n2 + i] = weight * sum[i];
        }
    };
    if (!bake::parallel_chunks(nodes, settings.thread_count, settings.progress, settings.progress_user_data, 0.0,
                               double(nodes), cancel, pass))
        return bake::Status::Cancelled;
    if (settings.progress && settings.progress(1.0f, settings.progress_user_data) != 0)
        return bake::Status::Cancelled;
    out->swap(result);
    return bake::Status::Ok;
}


}  // namespace opal::prt::probes
