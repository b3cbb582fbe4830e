// WaterSurface's world-units layer over the lattice (lattice.h): a grid of nx x ny square cells
// of side dx metres, stepped by a frame time dt in seconds split into equal sub-steps.
//
// Mapping (one sub-step of dt_s seconds is one lattice step; lattice speed e = dx / dt_s):
//   lengths   h_lat = h / dx,  z_b,lat = z_b / dx          (depth and terrain in cells)
//   velocity  u_lat = u dt_s / dx
//   gravity   g_lat = g dt_s^2 / dx
//   viscosity nu = (2 tau - 1) / 6 * dx^2 / dt_s,  so tau = 1/2 + 3 nu dt_s / dx^2
// With these the lattice's equations (h_t + div(h u) = 0, (h u)_t + div(h u u) + grad(g h^2 / 2)
// = -g h grad z_b + ...) are those of the world with every term multiplied by the same factor,
// and g_lat h_lat = g h (dt_s / dx)^2 is the squared wave Courant number (Zhou 2004; the solver
// of Ojeda & Susin 2013). The volume is sum h dx^2.
//
// tau is clamped to kMinTau (0.51, above the lattice's limit 1/2): a requested nu below
// (2 kMinTau - 1) / 6 * dx^2 / dt_s cannot be represented on this grid at this sub-step; then
// viscosity_clamped() is true and effective_viscosity() says what is simulated. Water's 1e-6 m^2/s
// is below it on any grid of practical size, so the grid's own viscosity is what is seen then.
//
// Sub-steps: step(dt) uses n = ceil(dt / dt_max) equal sub-steps of dt / n, where dt_max is the
// largest sub-step that keeps, over the current state (Lattice::measure()),
//   5 g_lat h_lat / 6 + 2 u_lat.u_lat / 3 <= kPositivityFraction (0.5) of the bound 1 (f_0^eq >= 0)
//   |u_lat| + sqrt(g_lat h_lat)          <= kSignalFraction (0.5) of the lattice speed 1,
// that is, in world units with A = max(5 g h / 6 + 2 u.u / 3) and B = max(|u| + sqrt(g h)),
//   dt_max = min(dx sqrt(kPositivityFraction / A), kSignalFraction dx / B).
// The bound is measured once at the start of step(), not between its sub-steps.
//
// Changing the sub-step: the lattice holds its populations in the units of the sub-step they
// were made with. When a step's sub-step differs from that one, the macroscopic h and u (world
// units) are kept and every cell is re-initialised at the equilibrium of the new units (g_lat,
// u_lat, tau follow the new sub-step); that resets the non-equilibrium parts of the populations
// (the viscous stresses, which relax again within a few sub-steps). A constant frame time over
// a state whose bound does not change keeps the same sub-step and never resets.
//
// Edits between steps set each affected cell to the equilibrium of its new h and u: a volume
// added over a disc raises every cell whose centre lies inside the disc by the same depth; a
// volume removed lowers those cells in proportion to their depth (so removing less than the
// water there never leaves a non-positive depth; removing all of it or more is refused); an
// impulse adds a velocity to those cells. Cell (x, y) has its centre at ((x + 1/2) dx, (y + 1/2) dx).
//
// Every refusal leaves the state unchanged, except kNonPositiveDepth from step(): then the
// state is that after the last sub-step that succeeded (the lattice refuses the failing one).
#pragma once

#include "water/sim/lattice.h"

#include <cstdint>
#include <memory_resource>

namespace opal::water::sim {

constexpr double kMinTau = 0.51;
constexpr double kPositivityFraction = 0.5;
constexpr double kSignalFraction = 0.5;

enum class SimulationStatus : uint8_t {
    kOk,
    kInvalidSize,            // nx or ny is 0, or nx * ny does not fit the index type
    kInvalidCellSize,        // dx is not finite or not positive
    kInvalidGravity,         // g is not finite or not positive
    kInvalidViscosity,       // nu is not finite or negative
    kInvalidDepth,           // a depth is not finite or not positive
    kInvalidEdges,           // one edge of an axis is periodic and the other is not
    kInvalidTimeStep,        // dt is not finite or negative
    kSubsteppingForbidden,   // the step needs more than one sub-step and sub-stepping is off
    kTooManySubsteps,        // the step needs more sub-steps than max_substeps (or than 2^31)
    kInvalidEdit,            // an edit's centre, radius, volume or velocity is not finite, the
                             // radius is not positive, or the disc covers no cell centre
    kRemovalTooLarge,        // removing at least all the water over the disc
    kNonPositiveDepth,       // a sub-step would leave a depth that is not positive and finite
};

struct SimulationSettings {
    uint32_t nx = 1, ny = 1;
    double cell_size = 0.1;   // dx, metres
    double gravity = 9.81;    // g, m/s^2
    double viscosity = 0.0;   // nu, m^2/s (>= 0; clamped up to what the grid represents)
    double depth = 1.0;       // initial depth everywhere, metres (bed 0, at rest)
    Edges edges;
    uint32_t threads = 1;     // >= 1, including the caller
    uint32_t max_substeps = 0;        // 0: no limit
    bool forbid_substepping = false;  // refuse a step that needs more than one sub-step
};

SimulationStatus check_settings(const SimulationSettings& settings);

// What step(dt) would do over the current state.
struct StepPlan {
    SimulationStatus status = SimulationStatus::kOk;
    uint32_t substeps = 0;     // n (0 for dt = 0)
    double substep = 0.0;      // dt / n, seconds
    double max_substep = 0.0;  // dt_max, seconds
};

template <typename Real>
class Simulation {
public:
    // `settings` must have passed check_settings.
    Simulation(const SimulationSettings& settings, std::pmr::memory_resource* memory = std::pmr::get_default_resource());

    uint32_t nx() const { return lattice_.nx(); }
    uint32_t ny() const { return lattice_.ny(); }
    const SimulationSettings& settings() const { return settings_; }
    const Lattice<Real>& lattice() const { return lattice_; }

    // Depth (m) and velocity (m/s) of every cell (nx * ny, row major; velocities may be nullptr
    // for rest), set at equilibrium. kInvalidDepth for a depth that is not positive and finite,
    // kInvalidEdit for a velocity that is not finite.
    SimulationStatus set_state(const Real* depth, const Real* ux, const Real* uy);
    // Terrain height z_b in metres (nx * ny); the depth is kept. kInvalidEdit if not finite.
    SimulationStatus set_bed(const Real* bed);

    StepPlan plan(double dt) const;
    // Advances by dt seconds in plan(dt).substeps sub-steps.
    SimulationStatus step(double dt);

    // World-unit fields of the current state (nx * ny, row major).
    const Real* depth() const { return h_.data(); }        // h, m
    const Real* surface() const { return eta_.data(); }    // eta = z_b + h, m
    const Real* velocity_x() const { return u_.data(); }   // m/s
    const Real* velocity_y() const { return v_.data(); }   // m/s
    const Real* bed() const { return bed_.data(); }        // z_b, m
    double total_volume() const;                           // sum h dx^2, m^3, summed in double

    SimulationStatus add_volume(double cx, double cy, double radius, double volume);
    SimulationStatus remove_volume(double cx, double cy, double radius, double volume);
    SimulationStatus add_velocity(double cx, double cy, double radius, double ux, double uy);

    double substep() const { return substep_; }  // the sub-step the populations are in, s
    uint32_t last_substeps() const { return last_substeps_; }
    double tau() const { return lattice_.settings().tau; }
    double effective_viscosity() const;  // (2 tau - 1) / 6 dx^2 / dt_s, m^2/s
    bool viscosity_clamped() const { return clamped_; }

private:
    // Re-initialises the populations at the equilibrium of the world fields in units of dt_s.
    void rescale(double dt_s);
    // World fields from the lattice's.
    void read_back();
    // Sets cell c's populations to the equilibrium of lattice depth h and velocity (u, v); the
    // caller updates the lattice's fields afterwards.
    void set_cell(uint32_t c, Real h, Real u, Real v);
    SimulationStatus select_disc(double cx, double cy, double radius);

    SimulationSettings settings_;
    Lattice<Real> lattice_;
    double dx_, substep_ = 0.0;
    uint32_t last_substeps_ = 0;
    bool clamped_ = false;
    core::Vector<Real> h_, u_, v_, eta_, bed_;
    core::Vector<uint32_t> cells_;  // the cells of the current edit
};

extern template class Simulation<float>;
extern template class Simulation<double>;

}  // namespace opal::water::sim
