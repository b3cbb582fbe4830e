// The world-units layer over the lattice (simulation.h): unit mapping, the sub-step rule and
// the edits.
#include "water/sim/simulation.h"

#include <algorithm>
#include <cmath>

namespace opal::water::sim {
namespace {

// The largest sub-step that keeps the bounds of simulation.h for A = max(5 g h / 6 + 2 u.u / 3)
// and B = max(|u| + sqrt(g h)), both in world units.
double max_substep_for(double a, double b, double dx) {
    return std::min(dx * std::sqrt(kPositivityFraction / a), kSignalFraction * dx / b);
}

double initial_substep(const SimulationSettings& s) {
    const double gh = s.gravity * s.depth;
    return max_substep_for(5.0 * gh / 6.0, std::sqrt(gh), s.cell_size);
}

double tau_of(double viscosity, double dt_s, double dx, bool* clamped) {
    const double tau = 0.5 + 3.0 * viscosity * dt_s / (dx * dx);
    *clamped = !(tau >= kMinTau);
    return *clamped ? kMinTau : tau;
}

LatticeSettings lattice_settings(const SimulationSettings& s) {
    const double dt_s = initial_substep(s);
    bool clamped = false;
    LatticeSettings l;
    l.nx = s.nx;
    l.ny = s.ny;
    l.gravity = s.gravity * dt_s * dt_s / s.cell_size;
    l.tau = tau_of(s.viscosity, dt_s, s.cell_size, &clamped);
    l.edges = s.edges;
    l.threads = s.threads;
    return l;
}

template <typename Real>
bool finite_or_null(const Real* values, size_t n) {
    return values == nullptr ||
           std::all_of(values, values + n, [](Real v) { return std::isfinite(double(v)); });
}

}  // namespace

SimulationStatus check_settings(const SimulationSettings& s) {
    LatticeSettings l;
    l.nx = s.nx;
    l.ny = s.ny;
    l.edges = s.edges;
    switch (check_settings(l)) {
        case LatticeStatus::kOk: break;
        case LatticeStatus::kInvalidEdges: return SimulationStatus::kInvalidEdges;
        default: return SimulationStatus::kInvalidSize;
    }
    if (!std::isfinite(s.cell_size) || !(s.cell_size > 0.0)) return SimulationStatus::kInvalidCellSize;
    if (!std::isfinite(s.gravity) || !(s.gravity > 0.0)) return SimulationStatus::kInvalidGravity;
    if (!std::isfinite(s.viscosity) || !(s.viscosity >= 0.0)) return SimulationStatus::kInvalidViscosity;
    if (!std::isfinite(s.depth) || !(s.depth > 0.0)) return SimulationStatus::kInvalidDepth;
    const double lattice_gravity = s.gravity * initial_substep(s) * initial_substep(s) / s.cell_size;
    if (!std::isfinite(lattice_gravity) || !(lattice_gravity > 0.0)) return SimulationStatus::kInvalidCellSize;
    return SimulationStatus::kOk;
}

template <typename Real>
Simulation<Real>::Simulation(const SimulationSettings& settings, std::pmr::memory_resource* memory)
    : settings_(settings),
      lattice_(lattice_settings(settings), memory),
      dx_(settings.cell_size),
      substep_(initial_substep(settings)),
      h_(memory),
      u_(memory),
      v_(memory),
      eta_(memory),
      bed_(memory),
      cells_(memory) {
    tau_of(settings_.viscosity, substep_, dx_, &clamped_);
    const size_t n = size_t(nx()) * ny();
    for (core::Vector<Real>* plane : {&h_, &u_, &v_, &eta_, &bed_}) plane->assign(n, Real(0));
    const core::Vector<Real> depth(n, Real(settings.depth), memory);
    set_state(depth.data(), nullptr, nullptr);
}

template <typename Real>
SimulationStatus Simulation<Real>::set_state(const Real* depth, const Real* ux, const Real* uy) {
    const size_t n = size_t(nx()) * ny();
    for (size_t c = 0; c < n; ++c)
        if (!std::isfinite(double(depth[c])) || !(depth[c] > Real(0))) return SimulationStatus::kInvalidDepth;
    if (!finite_or_null(ux, n) || !finite_or_null(uy, n)) return SimulationStatus::kInvalidEdit;
    std::pmr::memory_resource* memory = h_.get_allocator().resource();
    core::Vector<Real> h(n, memory), u(n, Real(0), memory), v(n, Real(0), memory);
    const double to_lattice = substep_ / dx_;
    for (size_t c = 0; c < n; ++c) {
        h[c] = Real(double(depth[c]) / dx_);
        if (!(h[c] > Real(0))) return SimulationStatus::kInvalidDepth;  // underflow of h / dx
        if (ux) u[c] = Real(double(ux[c]) * to_lattice);
        if (uy) v[c] = Real(double(uy[c]) * to_lattice);
    }
    if (lattice_.set_equilibrium(h.data(), u.data(), v.data()) != LatticeStatus::kOk)
        return SimulationStatus::kInvalidDepth;
    read_back();
    return SimulationStatus::kOk;
}

template <typename Real>
SimulationStatus Simulation<Real>::set_bed(const Real* bed) {
    const size_t n = size_t(nx()) * ny();
    if (!finite_or_null(bed, n) || bed == nullptr) return SimulationStatus::kInvalidEdit;
    for (size_t c = 0; c < n; ++c) {
        bed_[c] = bed[c];
        lattice_.bed()[c] = Real(double(bed[c]) / dx_);
    }
    read_back();
    return SimulationStatus::kOk;
}

template <typename Real>
StepPlan Simulation<Real>::plan(double dt) const {
    StepPlan p;
    if (!std::isfinite(dt) || dt < 0.0) {
        p.status = SimulationStatus::kInvalidTimeStep;
        return p;
    }
    // The lattice's measures at the current sub-step scale as dt_s^2 and dt_s.
    const LatticeMeasure m = lattice_.measure();
    const double a = m.positivity * dx_ * dx_ / (substep_ * substep_);
    const double b = m.signal_speed * dx_ / substep_;
    p.max_substep = max_substep_for(a, b, dx_);
    if (dt == 0.0) return p;
    const double ratio = dt / p.max_substep;
    if (!(ratio <= 2147483648.0)) {
        p.status = SimulationStatus::kTooManySubsteps;
        return p;
    }
    p.substeps = std::max(1u, uint32_t(std::ceil(ratio)));
    p.substep = dt / p.substeps;
    if (p.substeps > 1 && settings_.forbid_substepping)
        p.status = SimulationStatus::kSubsteppingForbidden;
    else if (settings_.max_substeps != 0 && p.substeps > settings_.max_substeps)
        p.status = SimulationStatus::kTooManySubsteps;
    return p;
}

template <typename Real>
SimulationStatus Simulation<Real>::step(double dt) {
    const StepPlan p = plan(dt);
    if (p.status != SimulationStatus::kOk) return p.status;
    last_substeps_ = 0;
    if (p.substeps == 0) return SimulationStatus::kOk;
    if (p.substep != substep_) rescale(p.substep);
    for (uint32_t k = 0; k < p.substeps; ++k) {
        if (lattice_.step() != LatticeStatus::kOk) {
            read_back();
            return SimulationStatus::kNonPositiveDepth;
        }
        last_substeps_ = k + 1;
    }
    read_back();
    return SimulationStatus::kOk;
}

template <typename Real>
void Simulation<Real>::rescale(double dt_s) {
    const size_t n = size_t(nx()) * ny();
    std::pmr::memory_resource* memory = h_.get_allocator().resource();
    const double ratio = dt_s / substep_;
    core::Vector<Real> h(lattice_.depth(), lattice_.depth() + n, memory), u(n, memory), v(n, memory);
    for (size_t c = 0; c < n; ++c) {
        u[c] = Real(double(lattice_.velocity_x()[c]) * ratio);
        v[c] = Real(double(lattice_.velocity_y()[c]) * ratio);
    }
    lattice_.set_parameters(settings_.gravity * dt_s * dt_s / dx_, tau_of(settings_.viscosity, dt_s, dx_, &clamped_));
    substep_ = dt_s;
    lattice_.set_equilibrium(h.data(), u.data(), v.data());  // depths already passed the lattice
}

template <typename Real>
void Simulation<Real>::read_back() {
    const double to_world = dx_ / substep_;
    for (size_t c = 0, n = size_t(nx()) * ny(); c < n; ++c) {
        h_[c] = Real(double(lattice_.depth()[c]) * dx_);
        u_[c] = Real(double(lattice_.velocity_x()[c]) * to_world);
        v_[c] = Real(double(lattice_.velocity_y()[c]) * to_world);
        eta_[c] = bed_[c] + h_[c];
    }
}

template <typename Real>
double Simulation<Real>::total_volume() const {
    double sum = 0.0;
    for (size_t c = 0, n = size_t(nx()) * ny(); c < n; ++c) sum += double(lattice_.depth()[c]);
    return sum * dx_ * dx_ * dx_;
}

template <typename Real>
double Simulation<Real>::effective_viscosity() const {
    return (2.0 * tau() - 1.0) / 6.0 * dx_ * dx_ / substep_;
}

template <typename Real>
SimulationStatus Simulation<Real>::select_disc(double cx, double cy, double radius) {
    cells_.clear();
    if (!std::isfinite(cx) || !std::isfinite(cy) || !std::isfinite(radius) || !(radius > 0.0))
        return SimulationStatus::kInvalidEdit;
    for (uint32_t y = 0; y < ny(); ++y)
        for (uint32_t x = 0; x < nx(); ++x) {
            const double px = (x + 0.5) * dx_ - cx, py = (y + 0.5) * dx_ - cy;
            if (px * px + py * py <= radius * radius) cells_.push_back(y * nx() + x);
        }
    return cells_.empty() ? SimulationStatus::kInvalidEdit : SimulationStatus::kOk;
}

template <typename Real>
void Simulation<Real>::set_cell(uint32_t c, Real h, Real u, Real v) {
    Real f[kDirections];
    equilibrium<Real>(h, u, v, Real(lattice_.settings().gravity), f);
    for (uint32_t i = 0; i < kDirections; ++i) lattice_.population(i)[c] = f[i];
}

template <typename Real>
SimulationStatus Simulation<Real>::add_volume(double cx, double cy, double radius, double volume) {
    if (!std::isfinite(volume) || volume < 0.0) return SimulationStatus::kInvalidEdit;
    const SimulationStatus s = select_disc(cx, cy, radius);
    if (s != SimulationStatus::kOk) return s;
    const double rise = volume / (double(cells_.size()) * dx_ * dx_ * dx_);  // lattice depth
    for (uint32_t c : cells_)
        if (!std::isfinite(double(Real(double(lattice_.depth()[c]) + rise)))) return SimulationStatus::kInvalidEdit;
    for (uint32_t c : cells_)
        set_cell(c, Real(double(lattice_.depth()[c]) + rise), lattice_.velocity_x()[c], lattice_.velocity_y()[c]);
    lattice_.update_fields();
    read_back();
    return SimulationStatus::kOk;
}

template <typename Real>
SimulationStatus Simulation<Real>::remove_volume(double cx, double cy, double radius, double volume) {
    if (!std::isfinite(volume) || volume < 0.0) return SimulationStatus::kInvalidEdit;
    const SimulationStatus s = select_disc(cx, cy, radius);
    if (s != SimulationStatus::kOk) return s;
    double there = 0.0;
    for (uint32_t c : cells_) there += double(lattice_.depth()[c]);
    there *= dx_ * dx_ * dx_;
    if (!(volume < there)) return SimulationStatus::kRemovalTooLarge;
    const double keep = 1.0 - volume / there;
    for (uint32_t c : cells_)
        if (!(Real(double(lattice_.depth()[c]) * keep) > Real(0))) return SimulationStatus::kRemovalTooLarge;
    for (uint32_t c : cells_)
        set_cell(c, Real(double(lattice_.depth()[c]) * keep), lattice_.velocity_x()[c], lattice_.velocity_y()[c]);
    lattice_.update_fields();
    read_back();
    return SimulationStatus::kOk;
}

template <typename Real>
SimulationStatus Simulation<Real>::add_velocity(double cx, double cy, double radius, double ux, double uy) {
    if (!std::isfinite(ux) || !std::isfinite(uy)) return SimulationStatus::kInvalidEdit;
    const SimulationStatus s = select_disc(cx, cy, radius);
    if (s != SimulationStatus::kOk) return s;
    const double to_lattice = substep_ / dx_;
    for (uint32_t c : cells_)
        set_cell(c, lattice_.depth()[c], Real(double(lattice_.velocity_x()[c]) + ux * to_lattice),
                 Real(double(lattice_.velocity_y()[c]) + uy * to_lattice));
    lattice_.update_fields();
    read_back();
    return SimulationStatus::kOk;
}

template class Simulation<float>;
template class Simulation<double>;

}  // namespace opal::water::sim
