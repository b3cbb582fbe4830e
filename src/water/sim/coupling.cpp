// Rigid-body coupling (coupling.h): column-sampled submerged volume, buoyancy, drag and the
// volume-conserving displacement edit.
#include "water/sim/coupling.h"

#include "water/sim/queries.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace opal::water::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kParallel = 1e-12;  // a direction component below this is treated as zero

struct Vec {
    double x = 0.0, y = 0.0, z = 0.0;
};

Vec operator+(Vec a, Vec b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec operator-(Vec a, Vec b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec operator*(double s, Vec a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(Vec a, Vec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec cross(Vec a, Vec b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
Vec load(const double v[3]) { return {v[0], v[1], v[2]}; }
void store(Vec a, double out[3]) {
    out[0] = a.x;
    out[1] = a.y;
    out[2] = a.z;
}

bool finite(const double* v, int n) {
    return std::all_of(v, v + n, [](double x) { return std::isfinite(x); });
}
bool positive(double v) { return std::isfinite(v) && v > 0.0; }

// An interval of world y along a vertical line; empty when lo > hi.
struct Span {
    double lo = -kInf, hi = kInf;
    bool empty() const { return !(lo <= hi); }
    void clip(double a, double b) {
        lo = std::max(lo, std::min(a, b));
        hi = std::min(hi, std::max(a, b));
    }
};

constexpr Span kNone{kInf, -kInf};

// Roots of a t^2 + b t + c <= 0 (a > 0) as a span.
Span quadratic(double a, double b, double c) {
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) return kNone;
    const double s = std::sqrt(disc);
    return {(-b - s) / (2.0 * a), (-b + s) / (2.0 * a)};
}

// A body with its rotation as a matrix: columns are the body axes in world coordinates.
struct Posed {
    BodyProxy body;
    Vec centre, axis[3];
    // The vertical line through (x, 0, z) in body coordinates: origin o + t d, t = world y.
    Vec origin(double x, double z) const {
        const Vec r = Vec{x, 0.0, z} - centre;
        return {dot(r, axis[0]), dot(r, axis[1]), dot(r, axis[2])};
    }
    Vec up() const { return {axis[0].y, axis[1].y, axis[2].y}; }
};

Posed pose(const BodyProxy& body) {
    Posed p;
    p.body = body;
    p.centre = load(body.position);
    const double* q = body.rotation;
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    p.axis[0] = {1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)};
    p.axis[1] = {2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)};
    p.axis[2] = {2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)};
    return p;
}

// A sphere of radius r about world centre c, met by the vertical line through (x, z).
Span sphere_span(Vec c, double r, double x, double z) {
    const double q = r * r - (x - c.x) * (x - c.x) - (z - c.z) * (z - c.z);
    if (q < 0.0) return kNone;
    const double s = std::sqrt(q);
    return {c.y - s, c.y + s};
}

Span box_span(const Posed& p, double x, double z) {
    const Vec o = p.origin(x, z), d = p.up();
    const double oc[3] = {o.x, o.y, o.z}, dc[3] = {d.x, d.y, d.z};
    Span s;
    for (int i = 0; i < 3; ++i) {
        const double h = p.body.half_extents[i];
        if (std::fabs(dc[i]) < kParallel) {
            if (std::fabs(oc[i]) > h) return kNone;
        } else {
            s.clip((-h - oc[i]) / dc[i], (h - oc[i]) / dc[i]);
        }
    }
    return s;
}

Span capsule_span(const Posed& p, double x, double z) {
    const double r = p.body.radius, l = p.body.half_height;
    const Vec o = p.origin(x, z), d = p.up();
    // The cylinder |axial| <= l; then the union with the end spheres (all convex, so the union
    // along the line is one interval).
    Span s;
    const double a = d.x * d.x + d.z * d.z, c = o.x * o.x + o.z * o.z - r * r;
    if (a < kParallel) {
        if (c > 0.0) s = kNone;
    } else {
        s = quadratic(a, 2.0 * (o.x * d.x + o.z * d.z), c);
    }
    if (!s.empty()) {
        if (std::fabs(d.y) < kParallel) {
            if (std::fabs(o.y) > l) s = kNone;
        } else {
            s.clip((-l - o.y) / d.y, (l - o.y) / d.y);
        }
    }
    for (double end : {-l, l}) {
        const Span e = sphere_span(p.centre + end * p.axis[1], r, x, z);
        if (e.empty()) continue;
        s = s.empty() ? e : Span{std::min(s.lo, e.lo), std::max(s.hi, e.hi)};
    }
    return s;
}

Span vertical_span(const Posed& p, double x, double z) {
    switch (p.body.shape) {
        case BodyShape::kSphere: return sphere_span(p.centre, p.body.radius, x, z);
        case BodyShape::kBox: return box_span(p, x, z);
        case BodyShape::kCapsule: return capsule_span(p, x, z);
    }
    return kNone;
}

// Half the body's world extent along x (i = 0), y (1) or z (2).
double half_extent(const Posed& p, int i) {
    auto component = [i](Vec v) { return i == 0 ? v.x : i == 1 ? v.y : v.z; };
    switch (p.body.shape) {
        case BodyShape::kSphere: return p.body.radius;
        case BodyShape::kBox: {
            double e = 0.0;
            for (int k = 0; k < 3; ++k) e += std::fabs(component(p.axis[k])) * p.body.half_extents[k];
            return e;
        }
        case BodyShape::kCapsule: return std::fabs(component(p.axis[1])) * p.body.half_height + p.body.radius;
    }
    return 0.0;
}

// The range of cell indices [first, last] in one axis that meets [lo, hi]; false if none.
bool cell_range(double lo, double hi, double dx, uint32_t n, uint32_t* first, uint32_t* last) {
    if (!(hi >= 0.0) || !(lo < n * dx)) return false;
    *first = lo <= 0.0 ? 0u : uint32_t(std::min(double(n - 1), std::floor(lo / dx)));
    *last = uint32_t(std::min(double(n - 1), std::floor(hi / dx)));
    return *first <= *last;
}

double projected_area(const Posed& p, Vec n) {
    const BodyProxy& b = p.body;
    switch (b.shape) {
        case BodyShape::kSphere: return kPi * b.radius * b.radius;
        case BodyShape::kBox: {
            const double nx = std::fabs(dot(n, p.axis[0])), ny = std::fabs(dot(n, p.axis[1])),
                         nz = std::fabs(dot(n, p.axis[2]));
            const double* e = b.half_extents;
            return 4.0 * (e[1] * e[2] * nx + e[0] * e[2] * ny + e[0] * e[1] * nz);
        }
        case BodyShape::kCapsule: {
            const double c = dot(n, p.axis[1]);
            return kPi * b.radius * b.radius + 4.0 * b.radius * b.half_height * std::sqrt(std::max(0.0, 1.0 - c * c));
        }
    }
    return 0.0;
}

}  // namespace

CouplingStatus check_body(const BodyProxy& b) {
    if (!finite(b.position, 3) || !finite(b.rotation, 4) || !finite(b.velocity, 3) || !finite(b.angular_velocity, 3))
        return CouplingStatus::kInvalidBody;
    const double* q = b.rotation;
    if (!positive(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])) return CouplingStatus::kInvalidBody;
    if (!std::isfinite(b.drag_coefficient) || b.drag_coefficient < 0.0) return CouplingStatus::kInvalidBody;
    switch (b.shape) {
        case BodyShape::kSphere: return positive(b.radius) ? CouplingStatus::kOk : CouplingStatus::kInvalidBody;
        case BodyShape::kBox:
            return positive(b.half_extents[0]) && positive(b.half_extents[1]) && positive(b.half_extents[2])
                       ? CouplingStatus::kOk
                       : CouplingStatus::kInvalidBody;
        case BodyShape::kCapsule:
            return positive(b.radius) && positive(b.half_height) ? CouplingStatus::kOk : CouplingStatus::kInvalidBody;
    }
    return CouplingStatus::kInvalidBody;
}

CouplingStatus check_settings(const CouplingSettings& s) {
    if (!positive(s.water_density) || s.samples < 1 || s.samples > 64) return CouplingStatus::kInvalidSettings;
    return CouplingStatus::kOk;
}

double body_volume(const BodyProxy& b) {
    switch (b.shape) {
        case BodyShape::kSphere: return 4.0 / 3.0 * kPi * b.radius * b.radius * b.radius;
        case BodyShape::kBox: return 8.0 * b.half_extents[0] * b.half_extents[1] * b.half_extents[2];
        case BodyShape::kCapsule:
            return kPi * b.radius * b.radius * (2.0 * b.half_height + 4.0 / 3.0 * b.radius);
    }
    return 0.0;
}

double projected_area(const BodyProxy& body, const double direction[3]) {
    return projected_area(pose(body), load(direction));
}

template <typename Real>
BodyForces body_forces(const Simulation<Real>& sim, const BodyProxy& body, const CouplingSettings& settings) {
    BodyForces out;
    out.status = check_body(body);
    if (out.status == CouplingStatus::kOk) out.status = check_settings(settings);
    store(load(body.position), out.centroid);
    if (out.status != CouplingStatus::kOk) return out;

    const Posed p = pose(body);
    const double dx = sim.settings().cell_size, g = sim.settings().gravity, rho = settings.water_density;
    const uint32_t samples = settings.samples;
    const double ex = half_extent(p, 0), ez = half_extent(p, 2), step = dx / samples, area = step * step;
    uint32_t i0, i1, j0, j1;
    double volume = 0.0;
    Vec moment;
    if (cell_range(p.centre.x - ex, p.centre.x + ex, dx, sim.nx(), &i0, &i1) &&
        cell_range(p.centre.z - ez, p.centre.z + ez, dx, sim.ny(), &j0, &j1)) {
        for (uint32_t j = j0; j <= j1; ++j)
            for (uint32_t i = i0; i <= i1; ++i) {
                const size_t c = size_t(j) * sim.nx() + i;
                const double bed = double(sim.bed()[c]), eta = double(sim.surface()[c]);
                for (uint32_t sj = 0; sj < samples; ++sj)
                    for (uint32_t si = 0; si < samples; ++si) {
                        const double x = i * dx + (si + 0.5) * step, z = j * dx + (sj + 0.5) * step;
                        const Span s = vertical_span(p, x, z);
                        const double lo = std::max(s.lo, bed), hi = std::min(s.hi, eta);
                        if (!(hi > lo)) continue;
                        const double v = (hi - lo) * area;
                        volume += v;
                        moment = moment + v * Vec{x, 0.5 * (lo + hi), z};
                    }
            }
    }
    out.volume = volume;
    if (!(volume > 0.0)) return out;

    const Vec centroid = (1.0 / volume) * moment, arm = centroid - p.centre;
    const Vec buoyancy{0.0, rho * g * volume, 0.0};
    // The water's velocity at the centroid, sampled as every surface query samples it (bilinear
    // between cell centres, periodic axes wrapping).
    SurfaceSample at;
    sample_surface(sim, &centroid.x, &centroid.z, 1, &at);
    const Vec water{at.velocity_x, 0.0, at.velocity_z};
    const Vec relative = load(body.velocity) + cross(load(body.angular_velocity), arm) - water;
    const double speed = std::sqrt(dot(relative, relative));
    Vec drag;
    if (speed > 0.0) {
        const double fraction = std::min(1.0, volume / body_volume(body));
        out.frontal_area = projected_area(p, (1.0 / speed) * relative) * fraction;
        drag = (-0.5 * rho * body.drag_coefficient * out.frontal_area * speed) * relative;
    }
    const Vec force = buoyancy + drag;
    store(centroid, out.centroid);
    store(buoyancy, out.buoyancy);
    store(drag, out.drag);
    store(force, out.force);
    store(cross(arm, force), out.torque);
    return out;
}

template <typename Real>
SimulationStatus displace(Simulation<Real>& sim, const BodyProxy& body, double previous_volume, double volume) {
    if (check_body(body) != CouplingStatus::kOk || !std::isfinite(previous_volume) || !std::isfinite(volume))
        return SimulationStatus::kInvalidEdit;
    const double change = volume - previous_volume;
    if (change == 0.0) return SimulationStatus::kOk;
    const Posed p = pose(body);
    const double radius = std::hypot(half_extent(p, 0), half_extent(p, 2));
    return change > 0.0 ? sim.add_volume(p.centre.x, p.centre.z, radius, change)
                        : sim.remove_volume(p.centre.x, p.centre.z, radius, -change);
}

template BodyForces body_forces<float>(const Simulation<float>&, const BodyProxy&, const CouplingSettings&);
template BodyForces body_forces<double>(const Simulation<double>&, const BodyProxy&, const CouplingSettings&);
template SimulationStatus displace<float>(Simulation<float>&, const BodyProxy&, double, double);
template SimulationStatus displace<double>(Simulation<double>&, const BodyProxy&, double, double);

}  // namespace opal::water::sim
