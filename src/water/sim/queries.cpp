// Point samples and ray casts against a simulation's free surface (queries.h).
#include "water/sim/queries.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace opal::water::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMaxBisections = 200;

// The two cells and the weight of the second one along one axis for a world position.
struct AxisSpan {
    uint32_t i0 = 0, i1 = 0;
    double f = 0.0;
    bool outside = false;
};

AxisSpan locate(double pos, double dx, uint32_t n, bool periodic) {
    AxisSpan s;
    double g = pos / dx - 0.5;  // in cells, 0 at the first centre
    if (periodic) {
        g -= double(n) * std::floor(g / double(n));
        if (!(g < double(n))) g = 0.0;  // rounding of a tiny negative g up to n
        s.i0 = std::min(uint32_t(g), n - 1);
        s.f = g - double(s.i0);
        s.i1 = s.i0 + 1 == n ? 0 : s.i0 + 1;
        return s;
    }
    s.outside = !(pos >= 0.0 && pos <= double(n) * dx);
    if (n == 1) return s;
    g = std::clamp(g, 0.0, double(n - 1));
    s.i0 = std::min(uint32_t(g), n - 2);
    s.f = g - double(s.i0);
    s.i1 = s.i0 + 1;
    return s;
}

// d field / d axis at cell i of a row or column (stride between neighbours), metres per metre.
template <typename Real>
double difference(const Real* field, size_t base, size_t stride, uint32_t i, uint32_t n, bool periodic, double dx) {
    if (n == 1) return 0.0;
    auto at = [&](uint32_t k) { return double(field[base + size_t(k) * stride]); };
    if (periodic) return (at(i + 1 == n ? 0 : i + 1) - at(i == 0 ? n - 1 : i - 1)) / (2.0 * dx);
    if (i == 0) return (at(1) - at(0)) / dx;
    if (i == n - 1) return (at(n - 1) - at(n - 2)) / dx;
    return (at(i + 1) - at(i - 1)) / (2.0 * dx);
}

template <typename Real>
class SurfaceView {
public:
    explicit SurfaceView(const Simulation<Real>& sim)
        : sim_(sim),
          nx_(sim.nx()),
          ny_(sim.ny()),
          dx_(sim.settings().cell_size),
          px_(sim.settings().edges.x_min == Edge::kPeriodic),
          pz_(sim.settings().edges.y_min == Edge::kPeriodic) {}

    bool periodic_x() const { return px_; }
    bool periodic_z() const { return pz_; }
    double width_x() const { return double(nx_) * dx_; }
    double width_z() const { return double(ny_) * dx_; }
    double cell_size() const { return dx_; }

    SurfaceSample sample(double x, double z) const {
        SurfaceSample s;
        if (!std::isfinite(x) || !std::isfinite(z)) {
            s.height = s.depth = s.velocity_x = s.velocity_z = kNaN;
            s.normal[0] = s.normal[1] = s.normal[2] = kNaN;
            s.outside = true;
            return s;
        }
        const AxisSpan ax = locate(x, dx_, nx_, px_), az = locate(z, dx_, ny_, pz_);
        s.outside = ax.outside || az.outside;
        s.height = bilinear(sim_.surface(), ax, az);
        s.depth = bilinear(sim_.depth(), ax, az);
        s.velocity_x = bilinear(sim_.velocity_x(), ax, az);
        s.velocity_z = bilinear(sim_.velocity_y(), ax, az);
        const double gx = gradient_bilinear(ax, az, true), gz = gradient_bilinear(ax, az, false);
        const double norm = std::sqrt(gx * gx + 1.0 + gz * gz);
        s.normal[0] = -gx / norm;
        s.normal[1] = 1.0 / norm;
        s.normal[2] = -gz / norm;
        s.wet = s.depth > kWetDepth;
        return s;
    }

    double height(double x, double z) const {
        return bilinear(sim_.surface(), locate(x, dx_, nx_, px_), locate(z, dx_, ny_, pz_));
    }

private:
    double cell(const Real* field, uint32_t i, uint32_t j) const { return double(field[size_t(j) * nx_ + i]); }

    double bilinear(const Real* field, const AxisSpan& ax, const AxisSpan& az) const {
        const double low = cell(field, ax.i0, az.i0) + ax.f * (cell(field, ax.i1, az.i0) - cell(field, ax.i0, az.i0));
        const double high = cell(field, ax.i0, az.i1) + ax.f * (cell(field, ax.i1, az.i1) - cell(field, ax.i0, az.i1));
        return low + az.f * (high - low);
    }

    // d eta / d x (along_x) or d eta / d z at cell (i, j).
    double gradient(uint32_t i, uint32_t j, bool along_x) const {
        const Real* eta = sim_.surface();
        if (along_x) return difference(eta, size_t(j) * nx_, 1, i, nx_, px_, dx_);
        return difference(eta, i, nx_, j, ny_, pz_, dx_);
    }

    double gradient_bilinear(const AxisSpan& ax, const AxisSpan& az, bool along_x) const {
        const double g00 = gradient(ax.i0, az.i0, along_x), g10 = gradient(ax.i1, az.i0, along_x);
        const double g01 = gradient(ax.i0, az.i1, along_x), g11 = gradient(ax.i1, az.i1, along_x);
        const double low = g00 + ax.f * (g10 - g00), high = g01 + ax.f * (g11 - g01);
        return low + az.f * (high - low);
    }

    const Simulation<Real>& sim_;
    uint32_t nx_, ny_;
    double dx_;
    bool px_, pz_;
};

// Narrows [t0, t1] to the part where origin + t d lies in [0, width] (a non-periodic axis).
void clip_axis(double origin, double d, double width, double* t0, double* t1) {
    if (d == 0.0) {
        if (!(origin >= 0.0 && origin <= width)) *t1 = -1.0;  // empty
        return;
    }
    double a = (0.0 - origin) / d, b = (width - origin) / d;
    if (a > b) std::swap(a, b);
    *t0 = std::max(*t0, a);
    *t1 = std::min(*t1, b);
}

template <typename Real>
RayHit cast(const SurfaceView<Real>& view, const SurfaceRay& ray, const RaySettings& settings) {
    RayHit hit;
    hit.t = kNaN;
    hit.point[0] = hit.point[1] = hit.point[2] = kNaN;
    const double* o = ray.origin;
    double d[3] = {ray.direction[0], ray.direction[1], ray.direction[2]};
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(o[k]) || !std::isfinite(d[k])) return hit;  // kInvalid
    const double length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(length > 0.0) || !std::isfinite(length)) return hit;
    for (double& c : d) c /= length;

    double t0 = 0.0, t1 = settings.max_distance;
    if (!view.periodic_x()) clip_axis(o[0], d[0], view.width_x(), &t0, &t1);
    if (!view.periodic_z()) clip_axis(o[2], d[2], view.width_z(), &t0, &t1);
    if (!(t0 <= t1)) {
        hit.result = RayResult::kOutside;
        return hit;
    }
    auto above = [&](double t) { return o[1] + t * d[1] - view.height(o[0] + t * d[0], o[2] + t * d[2]); };

    hit.result = RayResult::kNoCrossing;
    const double span = t1 - t0;
    const double steps = std::max(1.0, std::ceil(span / (0.5 * view.cell_size())));
    double a = t0, sa = above(t0);
    double b = a, sb = sa;
    bool found = sa == 0.0;
    for (double k = 1.0; !found && k <= steps; k += 1.0) {
        b = k == steps ? t1 : t0 + span * (k / steps);
        sb = above(b);
        if (sb == 0.0 || (sa < 0.0) != (sb < 0.0)) {
            found = true;
        } else {
            a = b;
            sa = sb;
        }
    }
    if (!found) return hit;
    if (sa == 0.0) {
        b = a;
    } else if (sb == 0.0) {
        a = b;
    }
    for (int k = 0; k < kMaxBisections && b - a > settings.tolerance; ++k) {
        const double m = 0.5 * (a + b), sm = above(m);
        if (sm == 0.0) {
            a = b = m;
        } else if ((sm < 0.0) == (sa < 0.0)) {
            a = m;
            sa = sm;
        } else {
            b = m;
        }
    }
    hit.result = RayResult::kHit;
    hit.t = 0.5 * (a + b);
    for (int k = 0; k < 3; ++k) hit.point[k] = o[k] + hit.t * d[k];
    return hit;
}

}  // namespace

template <typename Real>
void sample_surface(const Simulation<Real>& sim, const double* x, const double* z, size_t count, SurfaceSample* out) {
    const SurfaceView<Real> view(sim);
    for (size_t k = 0; k < count; ++k) out[k] = view.sample(x[k], z[k]);
}

template <typename Real>
void intersect_surface(const Simulation<Real>& sim, const SurfaceRay* rays, size_t count, const RaySettings& settings,
                       RayHit* out) {
    const bool valid = std::isfinite(settings.max_distance) && settings.max_distance > 0.0 &&
                       std::isfinite(settings.tolerance) && settings.tolerance > 0.0;
    const SurfaceView<Real> view(sim);
    for (size_t k = 0; k < count; ++k) {
        if (valid) {
            out[k] = cast(view, rays[k], settings);
        } else {
            out[k] = RayHit{};
            out[k].t = kNaN;
            out[k].point[0] = out[k].point[1] = out[k].point[2] = kNaN;
        }
    }
}

template void sample_surface<float>(const Simulation<float>&, const double*, const double*, size_t, SurfaceSample*);
template void sample_surface<double>(const Simulation<double>&, const double*, const double*, size_t, SurfaceSample*);
template void intersect_surface<float>(const Simulation<float>&, const SurfaceRay*, size_t, const RaySettings&,
                                       RayHit*);
template void intersect_surface<double>(const Simulation<double>&, const SurfaceRay*, size_t, const RaySettings&,
                                        RayHit*);

}  // namespace opal::water::sim
