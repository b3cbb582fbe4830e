#include "common/path_tracer.h"

#include "core/math.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <thread>
#include <vector>

namespace opal::tools {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Rng {  // splitmix64, seeded per pixel
    uint64_t state;
    double uniform() {
        uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return double((z ^ (z >> 31)) >> 11) * (1.0 / 9007199254740992.0);
    }
};

struct Hit {
    bool found = false;
    double position[3], geometric[3], normal[3], albedo[3];
};

class Tracer {
public:
    Tracer(const PathTraceScene& scene) : scene_(scene) {}
    ~Tracer() {
        if (rt_scene_) rtcReleaseScene(rt_scene_);
        if (device_) rtcReleaseDevice(device_);
    }
    bool build(std::string* error) {
        device_ = rtcNewDevice(nullptr);
        if (!device_) return fail(error, "rtcNewDevice failed");
        rt_scene_ = rtcNewScene(device_);
        RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
        rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, scene_.positions, 0,
                                   3 * sizeof(float), scene_.vertex_count);
        rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, scene_.indices, 0,
                                   3 * sizeof(uint32_t), scene_.triangle_count);
        rtcCommitGeometry(geometry);
        rtcAttachGeometry(rt_scene_, geometry);
        rtcReleaseGeometry(geometry);
        rtcCommitScene(rt_scene_);
        if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) return fail(error, "Embree scene build failed");
        double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
        for (uint32_t v = 0; v < scene_.vertex_count; ++v)
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], double(scene_.positions[3 * v + a]));
                hi[a] = std::max(hi[a], double(scene_.positions[3 * v + a]));
            }
        const double d = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                   (hi[2] - lo[2]) * (hi[2] - lo[2]));
        epsilon_ = 1e-5 * std::max(d, 1e-6);
        return true;
    }

    Hit intersect(const double origin[3], const double direction[3]) const {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRayHit rh{};
        rh.ray.org_x = float(origin[0]);
        rh.ray.org_y = float(origin[1]);
        rh.ray.org_z = float(origin[2]);
        rh.ray.dir_x = float(direction[0]);
        rh.ray.dir_y = float(direction[1]);
        rh.ray.dir_z = float(direction[2]);
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = std::numeric_limits<float>::infinity();
        rh.ray.mask = 0xFFFFFFFFu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(rt_scene_, &context, &rh);
        Hit hit;
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
        hit.found = true;
        const uint32_t* tri = scene_.indices + 3 * size_t(rh.hit.primID);
        const double w[3] = {1.0 - rh.hit.u - rh.hit.v, rh.hit.u, rh.hit.v};
        double g[3] = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
        normalise(g);
        for (int a = 0; a < 3; ++a) {
            hit.position[a] = origin[a] + double(rh.ray.tfar) * direction[a];
            hit.normal[a] = 0.0;
            hit.albedo[a] = 0.0;
            for (int k = 0; k < 3; ++k) {
                hit.normal[a] += w[k] * scene_.normals[3 * size_t(tri[k]) + a];
                hit.albedo[a] += w[k] * (scene_.albedos ? scene_.albedos[3 * size_t(tri[k]) + a] : 1.0);
            }
        }
        normalise(hit.normal);
        // Embree's geometric normal follows the winding; face it towards the shading normal so
        // the offset leaves on the lit side.
        const double s = g[0] * hit.normal[0] + g[1] * hit.normal[1] + g[2] * hit.normal[2] < 0.0 ? -1.0 : 1.0;
        for (int a = 0; a < 3; ++a) hit.geometric[a] = s * g[a];
        return hit;
    }

    // Radiance leaving `hit` (diffuse): rho times the cosine-weighted mean of the incident
    // radiance. `strata` > 0 stratifies this bounce's samples on a strata x strata grid.
    void shade(const Hit& hit, uint32_t depth, uint32_t samples, Rng& rng, double out[3]) const {
        double t[3], b[3];
        basis(hit.normal, t, b);
        double origin[3];
        for (int a = 0; a < 3; ++a) origin[a] = hit.position[a] + epsilon_ * hit.geometric[a];
        const uint32_t k = uint32_t(std::sqrt(double(samples)));
        double sum[3] = {0, 0, 0};
        for (uint32_t j = 0; j < samples; ++j) {
            double u1 = rng.uniform(), u2 = rng.uniform();
            if (j < k * k) {
                u1 = (double(j % k) + u1) / k;
                u2 = (double(j / k) + u2) / k;
            }
            // Cosine-weighted (Malley): pdf cos / pi, so the estimator is rho * mean(L_in).
            const double r = std::sqrt(u1), phi = 2.0 * kPi * u2, z = std::sqrt(std::max(0.0, 1.0 - u1));
            const double x = r * std::cos(phi), y = r * std::sin(phi);
            double d[3];
            for (int a = 0; a < 3; ++a) d[a] = x * t[a] + y * b[a] + z * hit.normal[a];
            // A direction under the geometric surface (possible with smooth normals) is blocked.
            if (d[0] * hit.geometric[0] + d[1] * hit.geometric[1] + d[2] * hit.geometric[2] <= 0.0) continue;
            const Hit next = intersect(origin, d);
            double incident[3] = {0, 0, 0};
            if (!next.found)
                scene_.environment(d, incident);
            else if (depth < scene_.bounces)
                shade(next, depth + 1, 1, rng, incident);
            for (int a = 0; a < 3; ++a) sum[a] += incident[a];
        }
        for (int a = 0; a < 3; ++a) out[a] = hit.albedo[a] * sum[a] / samples;
    }

private:
    static bool fail(std::string* error, const char* message) {
        if (error) *error = message;
        return false;
    }
    static void normalise(double v[3]) {
        const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if (l > 0.0)
            for (int a = 0; a < 3; ++a) v[a] /= l;
    }
    // An orthonormal frame (t, b, n) (Duff et al. 2017).
    static void basis(const double n[3], double t[3], double b[3]) {
        const double sign = std::copysign(1.0, n[2]);
        const double a = -1.0 / (sign + n[2]), c = n[0] * n[1] * a;
        t[0] = 1.0 + sign * n[0] * n[0] * a;
        t[1] = sign * c;
        t[2] = -sign * n[0];
        b[0] = c;
        b[1] = sign + n[1] * n[1] * a;
        b[2] = -n[1];
    }

    const PathTraceScene& scene_;
    RTCDevice device_ = nullptr;
    RTCScene rt_scene_ = nullptr;
    double epsilon_ = 1e-6;
};

}  // namespace

bool path_trace(const PathTraceScene& scene, const PathTraceSettings& settings, Image* image, std::string* error) {
    Tracer tracer(scene);
    if (!tracer.build(error)) return false;
    core::Mat4 vp = core::mat4_multiply(core::mat4_from(settings.projection), core::mat4_from(settings.view)), inverse;
    if (!core::mat4_invert(vp, &inverse)) {
        if (error) *error = "the view-projection matrix is singular";
        return false;
    }
    *image = Image(settings.width, settings.height);
    auto unproject = [&](double x, double y, double z, double out[3]) {
        double p[4];
        for (int r = 0; r < 4; ++r)
            p[r] = inverse.m[r] * x + inverse.m[4 + r] * y + inverse.m[8 + r] * z + inverse.m[12 + r];
        for (int a = 0; a < 3; ++a) out[a] = p[a] / p[3];
    };
    std::atomic<uint32_t> next_row{0};
    auto work = [&] {
        for (;;) {
            const uint32_t row = next_row.fetch_add(1);
            if (row >= settings.height) return;
            for (uint32_t column = 0; column < settings.width; ++column) {
                const double x = 2.0 * (column + 0.5) / settings.width - 1.0;
                const double y = 2.0 * (row + 0.5) / settings.height - 1.0;
                double near_point[3], far_point[3], d[3];
                unproject(x, y, -1.0, near_point);
                unproject(x, y, 1.0, far_point);
                for (int a = 0; a < 3; ++a) d[a] = far_point[a] - near_point[a];
                const double l = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                for (int a = 0; a < 3; ++a) d[a] /= l;
                const Hit hit = tracer.intersect(near_point, d);
                float* pixel = image->at(column, row);
                if (!hit.found) continue;
                Rng rng{settings.seed * 0x100000001B3ull + uint64_t(row) * settings.width + column};
                double radiance[3];
                tracer.shade(hit, 0, settings.samples_per_pixel, rng, radiance);
                for (int a = 0; a < 3; ++a) pixel[a] = float(radiance[a]);
                pixel[3] = 1.0f;
            }
        }
    };
    std::vector<std::thread> pool;
    for (uint32_t t = 1; t < std::max(1u, settings.threads); ++t) pool.emplace_back(work);
    work();
    for (auto& thread : pool) thread.join();
    return true;
}

}  // namespace opal::tools
