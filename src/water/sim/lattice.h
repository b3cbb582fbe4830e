// WaterSurface's solver core: the lattice-Boltzmann shallow-water model (D2Q9, BGK collision)
// of Salmon 1999 and Zhou 2004, as used by Ojeda & Susin 2013 ("Real-time rendering of
// enhanced shallow water fluid simulations"), in lattice units (dx = dt = 1, lattice speed 1).
//
//   f_i(x + e_i, t + 1) = f_i(x, t) - omega (f_i - f_i^eq) + F_i,   omega = 1 / tau
//   f_0^eq = h (1 - 5 g h / 6 - 2 u.u / 3)
//   f_i^eq = lambda_i h (g h / 6 + e_i.u / 3 + (e_i.u)^2 / 2 - u.u / 6),  i = 1..8
//   lambda_i = 1 on the axis links, 1/4 on the diagonals
//   h = sum_i f_i,  h u = sum_i e_i f_i,  kinematic viscosity nu = (2 tau - 1) / 6 (tau > 1/2)
//
// The bed-slope force is applied per link, centred (Zhou 2004):
//   F_i = -(lambda_i / 3) g hbar_i (z_b(x + e_i) - z_b(x)),  hbar_i = (h(x) + h(x + e_i)) / 2
// With the weights lambda_i / 3 the force balances the equilibrium's pressure term exactly, so a
// lake at rest over any terrain stays at rest to rounding (a uniform weight of 1/6 does not).
//
// Stability: f_0^eq >= 0 needs 5 g h / 6 + 2 u.u / 3 <= 1 (at rest, g h <= 6/5); keeping
// |u| + sqrt(g h) well below the lattice speed 1 keeps the scheme accurate. `measure()` returns
// the largest value of both over the grid, so a caller in world units can pick its sub-step
// count before stepping.
//
// Each edge of the grid is periodic (both edges of that axis), a no-slip wall (half-way
// bounce-back: mass is conserved exactly) or a free-slip wall (half-way specular reflection:
// the normal velocity component reverses, the tangential one is kept). A reflected link carries
// the bed-slope force between the two cells it joins (none for bounce-back, which returns to
// its own cell), which keeps a lake at rest exact next to walls too.
//
// Not handled here: dry cells (wet/dry fronts, moving shorelines). Every cell must stay wet; a
// step whose result would hold a depth that is not positive and finite is refused
// (LatticeStatus::kNonPositiveDepth) and leaves the state unchanged.
//
// Storage is structure of arrays: nine population planes (one allocation), ping-ponged, plus the macroscopic
// fields of the current state. The step is parallel over rows (core::parallel_chunks); each
// cell is computed by the same operations whatever the thread count and nothing is summed across
// threads, so results are bit-identical for any thread count.
#pragma once

#include "core/allocator.h"

#include <cstdint>
#include <memory_resource>

namespace opal::water::sim {

constexpr uint32_t kDirections = 9;
// Link directions: 0 rest, 1..4 axis (+x, +y, -x, -y), 5..8 diagonals (+x+y, -x+y, -x-y, +x-y).
constexpr int kEx[kDirections] = {0, 1, 0, -1, 0, 1, -1, -1, 1};
constexpr int kEy[kDirections] = {0, 0, 1, 0, -1, 1, 1, -1, -1};
constexpr uint32_t kOpposite[kDirections] = {0, 3, 4, 1, 2, 7, 8, 5, 6};

enum class Edge : uint8_t { kPeriodic, kWall, kFreeSlip };

struct Edges {
    Edge x_min = Edge::kPeriodic;
    Edge x_max = Edge::kPeriodic;
    Edge y_min = Edge::kPeriodic;
    Edge y_max = Edge::kPeriodic;
};

enum class LatticeStatus : uint8_t {
    kOk,
    kInvalidSize,        // nx or ny is 0, or nx * ny does not fit the index type
    kInvalidRelaxation,  // tau is not finite or not above 1/2
    kInvalidGravity,     // g is not finite or not positive
    kInvalidEdges,       // one edge of an axis is periodic and the other is not
    kNonPositiveDepth,   // a cell's depth is not positive and finite (no wet/dry handling)
};

struct LatticeSettings {
    uint32_t nx = 1, ny = 1;
    double gravity = 0.1;  // g in lattice units
    double tau = 0.6;      // relaxation time, > 1/2
    Edges edges;
    uint32_t threads = 1;  // >= 1, including the caller
};

// Largest values over the grid of the two stability measures (see the top of this file).
struct LatticeMeasure {
    double positivity = 0.0;   // max of 5 g h / 6 + 2 u.u / 3: f_0^eq >= 0 while <= 1
    double signal_speed = 0.0; // max of |u| + sqrt(g h), in lattice speeds
};

// Validates settings without building a lattice.
LatticeStatus check_settings(const LatticeSettings& settings);

// Equilibrium populations for depth h, velocity (ux, uy) and gravity g.
template <typename Real>
void equilibrium(Real h, Real ux, Real uy, Real g, Real out[kDirections]);

template <typename Real>
class Lattice {
public:
    // `settings` must have passed check_settings. Cells start at depth 1, velocity 0, bed 0.
    Lattice(const LatticeSettings& settings, std::pmr::memory_resource* memory = std::pmr::get_default_resource());

    uint32_t nx() const { return nx_; }
    uint32_t ny() const { return ny_; }
    const LatticeSettings& settings() const { return settings_; }
    void set_threads(uint32_t threads) { settings_.threads = threads < 1 ? 1 : threads; }
    // Changes g and tau (they must pass check_settings); the populations are left as they are,
    // so a caller that rescales its units re-initialises them (set_equilibrium).
    void set_parameters(double gravity, double tau);

    // Sets every cell to the equilibrium of its depth and velocity (arrays of nx * ny, row
    // major; velocity arrays may be nullptr for rest). Refuses a depth that is not positive
    // and finite (the state is unchanged then).
    LatticeStatus set_equilibrium(const Real* depth, const Real* ux, const Real* uy);
    // The terrain height z_b (nx * ny, row major); may change between steps.
    void set_bed(const Real* bed);
    Real* bed() { return bed_.data(); }
    const Real* bed() const { return bed_.data(); }

    // One collide-and-stream step. kNonPositiveDepth leaves the state as it was.
    LatticeStatus step();

    // Macroscopic fields of the current state (nx * ny, row major): h = sum_i f_i and
    // u = (sum_i e_i f_i) / h.
    const Real* depth() const { return h_.data(); }
    const Real* velocity_x() const { return u_.data(); }
    const Real* velocity_y() const { return v_.data(); }
    // Population plane i (nx * ny, row major).
    const Real* population(uint32_t i) const { return f_.data() + size_t(i) * nx_ * ny_; }
    Real* population(uint32_t i) { return f_.data() + size_t(i) * nx_ * ny_; }
    // Recomputes the macroscopic fields after populations were written directly; false (and
    // the fields hold the new values) if a depth is not positive and finite.
    bool update_fields();

    LatticeMeasure measure() const;

private:
    size_t index(uint32_t x, uint32_t y) const { return size_t(y) * nx_ + x; }
    void stream_rows(uint32_t first, uint32_t last);
    void fields_rows(const Real* f, Real* h, Real* u, Real* v, uint32_t first, uint32_t last);
    bool all_rows_ok() const;

    LatticeSettings settings_;
    uint32_t nx_, ny_;
    Real g_, omega_;
    core::Vector<Real> f_, next_;  // nine planes of nx * ny each, population i at i * nx * ny
    core::Vector<Real> h_, u_, v_, h_next_, u_next_, v_next_, bed_;
    core::Vector<uint8_t> row_ok_;  // per row, written by the pass that owns the row
};

extern template class Lattice<float>;
extern template class Lattice<double>;
extern template void equilibrium<float>(float, float, float, float, float*);
extern template void equilibrium<double>(double, double, double, double, double*);

}  // namespace opal::water::sim
