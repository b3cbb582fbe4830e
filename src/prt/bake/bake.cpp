// Diffuse transfer baking; see bake.h and the estimator documented in opal_prt.h.
#include "prt/bake/bake.h"

#include "prt/sh/sh.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

namespace opal::prt::bake {

Random vertex_stream(uint64_t seed, uint32_t index) {
    Random mix{seed};
    const uint64_t a = mix.next();
    Random second{a ^ (uint64_t(index) * 0xD1B54A32D192ED03ull)};
    return Random{second.next()};
}

namespace {

constexpr double kPi = 3.14159265358979323846;

// Orthonormal basis around a unit normal (Duff et al. 2017, "Building an orthonormal basis,
// revisited").
void basis(const double n[3], double t[3], double b[3]) {
    const double sign = n[2] >= 0.0 ? 1.0 : -1.0;
    const double a = -1.0 / (sign + n[2]);
    const double c = n[0] * n[1] * a;
    t[0] = 1.0 + sign * n[0] * n[0] * a;
    t[1] = sign * c;
    t[2] = -sign * n[0];
    b[0] = c;
    b[1] = sign + n[1] * n[1] * a;
    b[2] = -n[1];
}

}  // namespace

double sample_direction(const Vertex& v, uint32_t j, uint32_t k, Random& random, double out[3]) {
    const double xi1 = random.uniform(), xi2 = random.uniform();
    double u1 = xi1, u2 = xi2;
    if (j < k * k) {
        u1 = (double(j / k) + xi1) / double(k);
        u2 = (double(j % k) + xi2) / double(k);
    }
    const double z = u1;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = 2.0 * kPi * u2;
    const double x = r * std::cos(phi), y = r * std::sin(phi);
    for (int a = 0; a < 3; ++a) out[a] = x * v.tangent[a] + y * v.bitangent[a] + z * v.normal[a];
    return z;
}

namespace {

const char* embree_error_text(RTCError error) {
    switch (error) {
        case RTC_ERROR_NONE: return "no error";
        case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
        case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
        case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
        case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
        case RTC_ERROR_CANCELLED: return "cancelled";
        default: return "unknown error";
    }
}


}  // namespace

bool build_scene(const float* positions, uint32_t vertex_count, const uint32_t* indices, uint32_t triangle_count,
                 Embree* out, const char** error) {
    Embree& rt = *out;
    rt.device = rtcNewDevice(nullptr);
    if (!rt.device) {
        *error = embree_error_text(rtcGetDeviceError(nullptr));
        return false;
    }
    rt.scene = rtcNewScene(rt.device);
    RTCGeometry geometry = rtcNewGeometry(rt.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* p = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), vertex_count));
    auto* t = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(uint32_t), triangle_count));
    if (p && t) {
        std::copy(positions, positions + 3 * size_t(vertex_count), p);
        std::copy(indices, indices + 3 * size_t(triangle_count), t);
        rtcCommitGeometry(geometry);
        rtcAttachGeometry(rt.scene, geometry);
    }
    rtcReleaseGeometry(geometry);
    rtcCommitScene(rt.scene);
    const RTCError status = rtcGetDeviceError(rt.device);
    if (!p || !t || status != RTC_ERROR_NONE) {
        *error = embree_error_text(status);
        return false;
    }
    return true;
}

bool escapes(const Embree& rt, const float origin[3], const double direction[3]) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray{};
    ray.org_x = origin[0];
    ray.org_y = origin[1];
    ray.org_z = origin[2];
    ray.dir_x = float(direction[0]);
    ray.dir_y = float(direction[1]);
    ray.dir_z = float(direction[2]);
    ray.tnear = 0.0f;
    ray.tfar = std::numeric_limits<float>::infinity();
    ray.mask = 0xFFFFFFFFu;
    rtcOccluded1(rt.scene, &context, &ray);
    return ray.tfar >= 0.0f;  // Embree sets tfar to -inf on occlusion
}

uint32_t hemisphere_strata(uint32_t rays) {
    const uint32_t k = uint32_t(std::sqrt(double(rays)));
    return (k + 1) * (k + 1) <= rays ? k + 1 : k;  // guard sqrt rounding
}

std::vector<Vertex> prepare_vertices(const Mesh& mesh) {
    const uint32_t vertex_count = mesh.vertex_count;
    // Per-vertex frames, ray origins offset along the normal by a scene-scaled epsilon.
    double lo[3] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                    std::numeric_limits<double>::max()};
    double hi[3] = {-lo[0], -lo[1], -lo[2]};
    for (uint32_t v = 0; v < vertex_count; ++v)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], double(mesh.positions[3 * v + a]));
            hi[a] = std::max(hi[a], double(mesh.positions[3 * v + a]));
        }
    const double diagonal =
        std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
    const double epsilon = 2e-5 * std::max(diagonal, 1e-6);
    std::vector<Vertex> vertices(vertex_count);
    for (uint32_t v = 0; v < vertex_count; ++v) {
        Vertex& x = vertices[v];
        double n[3] = {mesh.normals[3 * v], mesh.normals[3 * v + 1], mesh.normals[3 * v + 2]};
        const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int a = 0; a < 3; ++a) {
            x.normal[a] = n[a] / length;
            x.origin[a] = double(mesh.positions[3 * v + a]) + epsilon * x.normal[a];
        }
        basis(x.normal, x.tangent, x.bitangent);
    }

    return vertices;
}

std::vector<double> vertex_albedo(const Mesh& mesh, int channels) {
    const uint32_t vertex_count = mesh.vertex_count;
    // Albedo per vertex and channel (mono: the RGB mean).
    std::vector<double> albedo(size_t(vertex_count) * channels, 1.0);
    if (mesh.albedos)
        for (uint32_t v = 0; v < vertex_count; ++v) {
            const float* a = mesh.albedos + 3 * size_t(v);
            if (channels == 3)
                for (int c = 0; c < 3; ++c) albedo[size_t(v) * 3 + c] = a[c];
            else
                albedo[v] = (double(a[0]) + double(a[1]) + double(a[2])) / 3.0;
        }
    return albedo;
}

bool first_hit(const Embree& rt, const float origin[3], const double direction[3], uint32_t* primitive, float* u,
               float* v) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit hit{};
    hit.ray.org_x = origin[0];
    hit.ray.org_y = origin[1];
    hit.ray.org_z = origin[2];
    hit.ray.dir_x = float(direction[0]);
    hit.ray.dir_y = float(direction[1]);
    hit.ray.dir_z = float(direction[2]);
    hit.ray.tnear = 0.0f;
    hit.ray.tfar = std::numeric_limits<float>::infinity();
    hit.ray.mask = 0xFFFFFFFFu;
    hit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rt.scene, &context, &hit);
    if (hit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    *primitive = hit.hit.primID;
    *u = hit.hit.u;
    *v = hit.hit.v;
    return true;
}

bool first_hit(const Embree& rt, const float origin[3], const double direction[3], uint32_t* primitive,
               double bary[3]) {
    float u, v;
    if (!first_hit(rt, origin, direction, primitive, &u, &v)) return false;
    bary[0] = 1.0 - double(u) - double(v);
    bary[1] = u;
    bary[2] = v;
    return true;
}

namespace {

// A pass-0 ray that hit the mesh, kept for the bounce passes: its cosine weight and where it hit.
struct CachedHit {
    double h = 0.0;
    uint32_t primitive = 0;
    float u = 0.0f, v = 0.0f;
};
// The most memory the hit cache of one bake may take; vertices beyond it re-trace.
constexpr uint64_t kHitCacheBytes = uint64_t(512) << 20;

}  // namespace

Status bake_diffuse(const Mesh& mesh, const Settings& settings, std::vector<double>* out, const char** error) {
    const uint32_t vertex_count = mesh.vertex_count;
    const int n2 = settings.order * settings.order;
    const int channels = settings.channels;
    const size_t stride = size_t(channels) * size_t(n2);
    const uint32_t rays = settings.rays_per_vertex;
    const uint32_t strata = hemisphere_strata(rays);
    const double weight = 2.0 / double(rays);  // (1/pi) * (2 pi / N)
    const uint32_t bounces = settings.mode == Mode::Interreflected ? settings.bounces : 0;
    const double total_work = double(vertex_count) * double(1 + bounces);
    std::atomic<bool> cancel{false};

    if (settings.progress && settings.progress(0.0f, settings.progress_user_data) != 0) return Status::Cancelled;

    const std::vector<Vertex> vertices = prepare_vertices(mesh);
    const std::vector<double> albedo = vertex_albedo(mesh, channels);

    Embree rt;
    if (settings.mode != Mode::Unshadowed) {
        if (!build_scene(mesh.positions, vertex_count, mesh.indices, mesh.triangle_count, &rt, error))
            return Status::EmbreeFailed;
    }

    // Pass 0: factored direct transfer (one vector, the same for every channel). With bounces to
    // come, the rays find their first hit instead of only testing occlusion, and each vertex's
    // hits are kept (up to kHitCacheBytes in all) so the bounce passes gather without tracing
    // again; a vertex that did not fit re-traces the same rays, so the result is the same bits.
    std::vector<double> direct(size_t(vertex_count) * n2);
    const bool shadowed = settings.mode != Mode::Unshadowed;
    std::vector<std::vector<CachedHit>> hit_cache(bounces > 0 ? vertex_count : 0);
    std::vector<uint8_t> cached(bounces > 0 ? vertex_count : 0, 0);
    std::atomic<uint64_t> cache_bytes{0};
    auto direct_pass = [&](uint32_t first, uint32_t last) {
        double y[sh::kMaxCoefficients];
        std::vector<CachedHit> hits;
        for (uint32_t v = first; v < last; ++v) {
            const Vertex& x = vertices[v];
            Random random = vertex_stream(settings.seed, v);
            double sum[sh::kMaxCoefficients] = {};
            hits.clear();
            const float origin[3] = {float(x.origin[0]), float(x.origin[1]), float(x.origin[2])};
            for (uint32_t j = 0; j < rays; ++j) {
                double s[3];
                const double h = sample_direction(x, j, strata, random, s);
                if (bounces > 0) {
                    CachedHit hit;
                    if (first_hit(rt, origin, s, &hit.primitive, &hit.u, &hit.v)) {
                        hit.h = h;
                        hits.push_back(hit);
                        continue;
                    }
                } else if (shadowed && !escapes(rt, origin, s)) {
                    continue;
                }
                sh::evaluate(settings.order, s[0], s[1], s[2], y);
                for (int i = 0; i < n2; ++i) sum[i] += h * y[i];
            }
            for (int i = 0; i < n2; ++i) direct[size_t(v) * n2 + i] = weight * sum[i];
            if (bounces > 0) {
                const uint64_t bytes = hits.size() * sizeof(CachedHit);
                if (cache_bytes.fetch_add(bytes, std::memory_order_relaxed) + bytes <= kHitCacheBytes) {
                    hit_cache[v] = hits;
                    cached[v] = 1;
                }
            }
        }
    };
    if (!parallel_chunks(vertex_count, settings.thread_count, settings.progress, settings.progress_user_data, 0.0,
                         total_work, cancel, direct_pass))
        return Status::Cancelled;

    // total: factored transfer summed over passes; previous: the last pass's unfactored transfer.
    std::vector<double> total(size_t(vertex_count) * stride), previous, current;
    for (uint32_t v = 0; v < vertex_count; ++v)
        for (int c = 0; c < channels; ++c)
            std::copy(direct.begin() + ptrdiff_t(size_t(v) * n2), direct.begin() + ptrdiff_t(size_t(v + 1) * n2),
                      total.begin() + ptrdiff_t(size_t(v) * stride + size_t(c) * n2));
    if (bounces > 0) {
        previous.resize(total.size());
        current.resize(total.size());
        for (size_t v = 0; v < vertex_count; ++v)
            for (size_t e = 0; e < stride; ++e) previous[v * stride + e] = albedo[v * channels + e / n2] * total[v * stride + e];
    }
    for (uint32_t b = 1; b <= bounces; ++b) {
        auto bounce_pass = [&](uint32_t first, uint32_t last) {
            for (uint32_t v = first; v < last; ++v) {
                const Vertex& x = vertices[v];
                Random random = vertex_stream(settings.seed, v);  // the same directions as pass 0
                double sum[3 * sh::kMaxCoefficients] = {};
                auto gather = [&](const CachedHit& hit) {
                    const double u = hit.u, w = hit.v;
                    const double bary[3] = {1.0 - u - w, u, w};
                    const uint32_t* tri = mesh.indices + 3 * size_t(hit.primitive);
                    for (int corner = 0; corner < 3; ++corner) {
                        const double* src = previous.data() + size_t(tri[corner]) * stride;
                        const double f = hit.h * bary[corner];
                        for (size_t e = 0; e < stride; ++e) sum[e] += f * src[e];
                    }
                };
                if (cached[v]) {
                    for (const CachedHit& hit : hit_cache[v]) gather(hit);
                } else {
                    const float origin[3] = {float(x.origin[0]), float(x.origin[1]), float(x.origin[2])};
                    for (uint32_t j = 0; j < rays; ++j) {
                        double s[3];
                        CachedHit hit;
                        hit.h = sample_direction(x, j, strata, random, s);
                        if (first_hit(rt, origin, s, &hit.primitive, &hit.u, &hit.v)) gather(hit);
                    }
                }
                for (size_t e = 0; e < stride; ++e) {
                    const double value = weight * sum[e];
                    total[size_t(v) * stride + e] += value;
                    current[size_t(v) * stride + e] = albedo[size_t(v) * channels + e / n2] * value;
                }
            }
        };
        if (!parallel_chunks(vertex_count, settings.thread_count, settings.progress, settings.progress_user_data,
                             double(b) * vertex_count, total_work, cancel, bounce_pass))
            return Status::Cancelled;
        previous.swap(current);
    }

    if (settings.include_albedo)
        for (size_t v = 0; v < vertex_count; ++v)
            for (size_t e = 0; e < stride; ++e) total[v * stride + e] *= albedo[v * channels + e / n2];
    if (settings.progress && settings.progress(1.0f, settings.progress_user_data) != 0) return Status::Cancelled;
    out->swap(total);
    return Status::Ok;
}

}  // namespace opal::prt::bake
