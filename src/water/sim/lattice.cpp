// The D2Q9 shallow-water lattice (lattice.h): equilibrium, the fused collide-and-stream step
// (pull form: each cell gathers the post-collision populations that arrive at it, so rows are
// independent) and the boundary rules.
#include "water/sim/lattice.h"

#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace opal::water::sim {
namespace {

// The direction with the x (or y) component of e_i reversed.
constexpr uint32_t kMirrorX[kDirections] = {0, 3, 2, 1, 4, 6, 5, 8, 7};
constexpr uint32_t kMirrorY[kDirections] = {0, 1, 4, 3, 2, 8, 7, 6, 5};

// Equilibrium population i (lattice.h, top).
template <typename Real>
inline Real equilibrium_one(uint32_t i, Real h, Real ux, Real uy, Real g) {
    const Real uu = ux * ux + uy * uy;
    if (i == 0) return h * (Real(1) - Real(5) * g * h / Real(6) - Real(2) * uu / Real(3));
    const Real eu = Real(kEx[i]) * ux + Real(kEy[i]) * uy;
    const Real lambda = i < 5 ? Real(1) : Real(0.25);
    return lambda * h * (g * h / Real(6) + eu / Real(3) + eu * eu / Real(2) - uu / Real(6));
}

bool sides_match(Edge a, Edge b) { return (a == Edge::kPeriodic) == (b == Edge::kPeriodic); }

}  // namespace

LatticeStatus check_settings(const LatticeSettings& s) {
    if (s.nx == 0 || s.ny == 0 || uint64_t(s.nx) * s.ny > uint64_t(std::numeric_limits<uint32_t>::max()))
        return LatticeStatus::kInvalidSize;
    if (!std::isfinite(s.tau) || !(s.tau > 0.5)) return LatticeStatus::kInvalidRelaxation;
    if (!std::isfinite(s.gravity) || !(s.gravity > 0.0)) return LatticeStatus::kInvalidGravity;
    if (!sides_match(s.edges.x_min, s.edges.x_max) || !sides_match(s.edges.y_min, s.edges.y_max))
        return LatticeStatus::kInvalidEdges;
    return LatticeStatus::kOk;
}

template <typename Real>
void equilibrium(Real h, Real ux, Real uy, Real g, Real out[kDirections]) {
    for (uint32_t i = 0; i < kDirections; ++i) out[i] = equilibrium_one(i, h, ux, uy, g);
}

template <typename Real>
Lattice<Real>::Lattice(const LatticeSettings& settings, std::pmr::memory_resource* memory)
    : settings_(settings),
      nx_(settings.nx),
      ny_(settings.ny),
      g_(Real(settings.gravity)),
      omega_(Real(1.0 / settings.tau)),
      f_(memory),
      next_(memory),
      h_(memory),
      u_(memory),
      v_(memory),
      h_next_(memory),
      u_next_(memory),
      v_next_(memory),
      bed_(memory),
      row_ok_(memory) {
    settings_.threads = std::max(1u, settings.threads);
    const size_t n = size_t(nx_) * ny_;
    f_.assign(n * kDirections, Real(0));
    next_.assign(n * kDirections, Real(0));
    for (core::Vector<Real>* plane : {&h_, &u_, &v_, &h_next_, &u_next_, &v_next_, &bed_}) plane->assign(n, Real(0));
    row_ok_.assign(ny_, 1);
    const core::Vector<Real> one(n, Real(1), memory);
    set_equilibrium(one.data(), nullptr, nullptr);
}

template <typename Real>
LatticeStatus Lattice<Real>::set_equilibrium(const Real* depth, const Real* ux, const Real* uy) {
    const size_t n = size_t(nx_) * ny_;
    for (size_t c = 0; c < n; ++c)
        if (!std::isfinite(depth[c]) || !(depth[c] > Real(0))) return LatticeStatus::kNonPositiveDepth;
    for (size_t c = 0; c < n; ++c) {
        const Real u = ux ? ux[c] : Real(0), v = uy ? uy[c] : Real(0);
        for (uint32_t i = 0; i < kDirections; ++i) f_[i * n + c] = equilibrium_one(i, depth[c], u, v, g_);
    }
    return update_fields() ? LatticeStatus::kOk : LatticeStatus::kNonPositiveDepth;
}

template <typename Real>
void Lattice<Real>::set_parameters(double gravity, double tau) {
    settings_.gravity = gravity;
    settings_.tau = tau;
    g_ = Real(gravity);
    omega_ = Real(1.0 / tau);
}

template <typename Real>
void Lattice<Real>::set_bed(const Real* bed) {
    std::copy(bed, bed + size_t(nx_) * ny_, bed_.begin());
}

template <typename Real>
void Lattice<Real>::fields_rows(const Real* f, Real* h, Real* u, Real* v, uint32_t first,
                                uint32_t last) {
    const size_t n = size_t(nx_) * ny_;
    for (uint32_t y = first; y < last; ++y) {
        bool ok = true;
        for (uint32_t x = 0; x < nx_; ++x) {
            const size_t c = index(x, y);
            Real depth = Real(0), mx = Real(0), my = Real(0);
            for (uint32_t i = 0; i < kDirections; ++i) {
                const Real fi = f[i * n + c];
                depth += fi;
                mx += Real(kEx[i]) * fi;
                my += Real(kEy[i]) * fi;
            }
            h[c] = depth;
            u[c] = mx / depth;
            v[c] = my / depth;
            ok = ok && depth > Real(0) && std::isfinite(depth) && std::isfinite(u[c]) && std::isfinite(v[c]);
        }
        row_ok_[y] = ok ? 1 : 0;
    }
}

template <typename Real>
bool Lattice<Real>::all_rows_ok() const {
    return std::all_of(row_ok_.begin(), row_ok_.end(), [](uint8_t ok) { return ok != 0; });
}

template <typename Real>
bool Lattice<Real>::update_fields() {
    std::atomic<bool> never{false};
    core::parallel_chunks(ny_, settings_.threads, nullptr, nullptr, 0.0, 1.0, never, [&](uint32_t first, uint32_t last) {
        fields_rows(f_.data(), h_.data(), u_.data(), v_.data(), first, last);
    });
    return all_rows_ok();
}

template <typename Real>
void Lattice<Real>::stream_rows(uint32_t first, uint32_t last) {
    const Edges& edges = settings_.edges;
    const int nx = int(nx_), ny = int(ny_);
    const size_t n = size_t(nx_) * ny_;
    for (uint32_t y = first; y < last; ++y) {
        for (uint32_t x = 0; x < nx_; ++x) {
            const size_t target = index(x, y);
            for (uint32_t i = 0; i < kDirections; ++i) {
                // Where population i arriving at (x, y) comes from: the upstream cell, or, when
                // that is beyond an edge, the image the edge rule gives.
                int sx = int(x) - kEx[i], sy = int(y) - kEy[i];
                uint32_t d = i;
                const bool out_x = sx < 0 || sx >= nx, out_y = sy < 0 || sy >= ny;
                const Edge edge_x = sx < 0 ? edges.x_min : edges.x_max;
                const Edge edge_y = sy < 0 ? edges.y_min : edges.y_max;
                if ((out_x && edge_x == Edge::kWall) || (out_y && edge_y == Edge::kWall)) {
                    // Half-way bounce-back: what this cell sent towards the wall comes back reversed.
                    sx = int(x);
                    sy = int(y);
                    d = kOpposite[i];
                } else {
                    if (out_x) {
                        if (edge_x == Edge::kPeriodic) {
                            sx = (sx + nx) % nx;
                        } else {  // specular: the population left this column with e_x reversed
                            sx = int(x);
                            d = kMirrorX[d];
                        }
                    }
                    if (out_y) {
                        if (edge_y == Edge::kPeriodic) {
                            sy = (sy + ny) % ny;
                        } else {
                            sy = int(y);
                            d = kMirrorY[d];
                        }
                    }
                }
                const size_t source = index(uint32_t(sx), uint32_t(sy));
                const Real fs = f_[d * n + source];
                Real post = fs - omega_ * (fs - equilibrium_one(d, h_[source], u_[source], v_[source], g_));
                // The bed-slope force of the link between the cells the population actually
                // joins: zero for bounce-back (it returns to its own cell), the tangential step's
                // for a specular reflection, so a lake at rest stays exact at every edge.
                if (i != 0) {
                    const Real weight = i < 5 ? Real(1) / Real(3) : Real(1) / Real(12);
                    const Real h_bar = (h_[source] + h_[target]) / Real(2);
                    post -= weight * g_ * h_bar * (bed_[target] - bed_[source]);
                }
                next_[i * n + target] = post;
            }
        }
    }
}

template <typename Real>
LatticeStatus Lattice<Real>::step() {
    std::atomic<bool> never{false};
    core::parallel_chunks(ny_, settings_.threads, nullptr, nullptr, 0.0, 1.0, never, [&](uint32_t first, uint32_t last) {
        stream_rows(first, last);
        fields_rows(next_.data(), h_next_.data(), u_next_.data(), v_next_.data(), first, last);
    });
    if (!all_rows_ok()) return LatticeStatus::kNonPositiveDepth;
    f_.swap(next_);
    h_.swap(h_next_);
    u_.swap(u_next_);
    v_.swap(v_next_);
    return LatticeStatus::kOk;
}

template <typename Real>
LatticeMeasure Lattice<Real>::measure() const {
    LatticeMeasure m;
    const double g = double(g_);
    for (size_t c = 0, n = size_t(nx_) * ny_; c < n; ++c) {
        const double h = double(h_[c]), uu = double(u_[c]) * double(u_[c]) + double(v_[c]) * double(v_[c]);
        m.positivity = std::max(m.positivity, 5.0 * g * h / 6.0 + 2.0 * uu / 3.0);
        m.signal_speed = std::max(m.signal_speed, std::sqrt(uu) + std::sqrt(g * h));
    }
    return m;
}

template class Lattice<float>;
template class Lattice<double>;
template void equilibrium<float>(float, float, float, float, float*);
template void equilibrium<double>(double, double, double, double, double*);

}  // namespace opal::water::sim
