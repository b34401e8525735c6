// A Kestrel run: start-up, time loop, outputs.
#include "app/simulation.hpp"

#include <mpi.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>
#include <optional>
#include <utility>

#include "app/run_banner.hpp"
#include "core/error.hpp"
#include "domain/particle_fields.hpp"
#include "core/constants.hpp"
#include "io/parameter_reader.hpp"
#include "physics/conserved_quantities.hpp"

namespace kestrel {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string format_duration(double s) {
  char buf[48];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s / 3600),
                  static_cast<int>(std::fmod(s, 3600) / 60));
  else if (s >= 60)
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60),
                  static_cast<int>(std::fmod(s, 60)));
  else
    std::snprintf(buf, sizeof buf, "%.1fs", s);
  return buf;
}

std::string percent(double part, double whole) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * part / std::max(whole, 1.0));
  return buf;
}

// task_times.txt: the steps' task time by kind (thread-seconds), the SPH tree rebuilds' (with
// SPH: their wall time x threads, every thread taking part) and the rest of the steps' thread
// time (threads waiting on dependencies, and the serial work between the graphs), each with
// its share of the steps' wall time x threads. Written whole to a temporary file, then
// renamed. Returns the line printed at the end of the run: the parts of at least 1 %, largest
// first.
std::string write_task_times(const std::filesystem::path& file, const TaskTimes& times,
                             std::optional<std::pair<std::int64_t, double>> rebuilds,
                             double steps_wall, int threads, std::int64_t steps) {
  struct Part {
    std::string name;
    std::uint64_t tasks;
    double seconds;
  };
  std::vector<Part> parts;
  double busy = 0.0;
  for (std::size_t k = 0; k < task_kinds::count; ++k) {
    const int kind = static_cast<int>(k);
    if (times.tasks(kind) == 0) continue;
    parts.push_back({std::string(task_kinds::name(kind)), times.tasks(kind), times.seconds(kind)});
    busy += times.seconds(kind);
  }
  const double total = steps_wall * threads;
  if (rebuilds) {
    parts.push_back({"rebuilds", static_cast<std::uint64_t>(rebuilds->first),
                     rebuilds->second * threads});
    busy += rebuilds->second * threads;
  }
  parts.push_back({"other", 0, std::max(total - busy, 0.0)});
  const std::filesystem::path partial = file.string() + ".partial";
  {
    std::ofstream out(partial);
    out << "# Kestrel task times over " << steps << " steps on " << threads
        << " thread(s): the steps' wall time " << steps_wall << " s x " << threads
        << " threads = " << total << " thread-seconds\n"
        << "# seconds: the tasks' own time summed over the threads; rebuilds (SPH tree): their "
           "wall time x threads; other: the rest (waiting on dependencies, serial work between "
           "graphs)\n"
        << "#                   kind        tasks      seconds   share\n";
    char buf[160];
    for (const Part& p : parts) {
      std::snprintf(buf, sizeof buf, "%24s %12llu %12.6f %7.4f\n", p.name.c_str(),
                    static_cast<unsigned long long>(p.tasks), p.seconds,
                    total > 0 ? p.seconds / total : 0.0);
      out << buf;
    }
    out.close();  // the last buffered bytes are written here: checked below with the rest
    if (!out) {
      std::error_code ignored;  // no half-written file left behind, as for the snapshots
      std::filesystem::remove(partial, ignored);
      throw std::runtime_error(partial.string() + ": cannot write the task times");
    }
  }
  std::filesystem::rename(partial, file);
  std::sort(parts.begin(), parts.end(),
            [](const Part& a, const Part& b) { return a.seconds > b.seconds; });
  std::string line;
  for (const Part& p : parts) {
    if (total <= 0 || p.seconds < 0.01 * total) continue;
    char share[32];
    std::snprintf(share, sizeof share, " %.1f %%", 100.0 * p.seconds / total);
    line += (line.empty() ? "" : ", ") + p.name + share;
  }
  return line;
}

// Snapshot fields of gravity (SWIFT's names): the specific potential (self-gravity and external)
// and the acceleration, at the output time.
std::vector<OutputField> gravity_output_fields(const GravityFieldsOfType& g) {
  std::vector<OutputField> f;
  f.push_back({.name = "Potentials",
               .description = "Gravitational potentials (specific, self-gravity plus external "
                              "potential) of the particles",
               .dimensions = dimension::energy_per_mass,
               .real_components = {g.potential}});
  f.push_back({.name = "Accelerations",
               .description = "Gravitational accelerations (self-gravity plus external "
                              "potential) of the particles",
               .dimensions = dimension::acceleration,
               .real_components = {g.ax, g.ay, g.az}});
  return f;
}

// A particle type's arrays together with its gravity fields (if any), so that sorting into the
// snapshot's cells permutes both.
template <class Particles>
struct SortedWithGravity {
  Particles& particles;
  GravityFieldsOfType* gravity;
  std::vector<double>& x = particles.x;
  std::vector<double>& y = particles.y;
  std::vector<double>& z = particles.z;
  std::size_t size() const { return particles.size(); }
  template <class F>
  void for_each_array(F&& f) {
    particles.for_each_array(f);
    if (!gravity) return;
    for (auto* a : {&gravity->potential, &gravity->self_potential, &gravity->external_potential,
                    &gravity->ax, &gravity->ay, &gravity->az})
      f(*a);
  }
};

InitialConditionsContext ic_context(const RunParameters& p) {
  InitialConditionsContext c;
  c.internal_units = p.internal_units;
  c.hydro_enabled = p.physics.hydro == HydroChoice::sph;
  c.resolution_eta = p.sph.resolution_eta;
  c.little_h = p.cosmology.h;
  c.a_begin = p.cosmology.a_begin;
  return c;
}

}  // namespace

Simulation::Simulation(RunParameters params, int threads)
    : params_(std::move(params)), threads_(threads) {
  check_enabled_physics();
  const auto& ic = params_.initial_conditions;
  if ((ic.cleanup_h_factors || ic.cleanup_velocity_factors) && !params_.physics.cosmology)
    throw InputError(params_.file.string() +
                     ": InitialConditions:cleanup_h_factors and cleanup_velocity_factors need "
                     "Physics:cosmology: true (they use Cosmology:h and a_begin)");
  state_ = read_initial_conditions(ic, ic_context(params_));
  time_ = params_.time_integration.time_begin;
  grid_ = TopLevelGrid::make(state_.box, 0.0, params_.scheduler.max_top_level_cells);
  if (params_.physics.hydro == HydroChoice::sph) prepare_gas();
  if (params_.physics.self_gravity ||
      params_.physics.external_potential != ExternalPotentialChoice::none)
    prepare_gravity();
}

Simulation::~Simulation() = default;

namespace {
// Mean molecular weight of primordial gas with hydrogen mass fraction X, neutral below the
// ionisation temperature and fully ionised above it.
double mean_molecular_weight(double T, const SphParameters& sph) {
  const double X = sph.H_mass_fraction;
  return T > sph.H_ionization_temperature ? 4.0 / (8.0 - 5.0 * (1.0 - X)) : 4.0 / (1.0 + 3.0 * X);
}
}  // namespace

void Simulation::prepare_gas() {
  if (state_.particles.gas.size() == 0)
    throw InputError(params_.initial_conditions.file_name.string() +
                     ": Physics:hydro is sph but the file holds no gas (PartType0)");
  const auto constants = PhysicalConstants::in_units(params_.internal_units, params_.G_override);
  const auto& sph = params_.sph;
  const double gamma = params_.eos.gamma;
  auto u_of_temperature = [&](double T) {
    const double T_internal = T / params_.internal_units.temperature_in_cgs();
    return constants.boltzmann_k * T_internal /
           ((gamma - 1.0) * mean_molecular_weight(T, sph) * constants.hydrogen_mass);
  };
  if (sph.initial_temperature > 0.0) {
    const double u0 = u_of_temperature(sph.initial_temperature);
    std::fill(state_.particles.gas.u.begin(), state_.particles.gas.u.end(), u0);
    state_.notes.push_back("SPH:initial_temperature set every gas internal energy to " +
                           format_double(u0));
  }
  SphSolverSettings s;
  s.sph = sph;
  s.eos = EquationOfState::from(params_.eos);
  s.box = state_.box;
  s.tree.task_cell_size = params_.scheduler.cell_split_size;
  s.tree.max_top_level_cells = params_.scheduler.max_top_level_cells;
  s.tree.leaf_size = std::min(params_.scheduler.cell_split_size, params_.scheduler.leaf_size);
  const auto& ti = params_.time_integration;
  s.time.timeline = Timeline(ti.time_begin, ti.time_end);
  s.time.dt_min = ti.dt_min;
  s.time.dt_max = ti.dt_max;
  s.time.global_time_step = ti.global_time_step;
  s.time.limiter = ti.time_step_limiter;
  s.time.limiter_bins = std::countr_zero(static_cast<unsigned>(ti.time_step_limiter_ratio));
  s.time.wake_up_bins =
      std::countr_zero(static_cast<unsigned>(ti.time_step_limiter_wake_up_ratio));
  s.time.neighbour_consistent_kick = ti.neighbour_consistent_kick;
  s.u_min = sph.minimal_temperature > 0.0 ? u_of_temperature(sph.minimal_temperature) : 0.0;
  const auto& ph = params_.physics;
  s.gravity.on = ph.self_gravity || ph.external_potential != ExternalPotentialChoice::none;
  s.gravity.eta = params_.gravity.eta;
  // The criterion sqrt(2 eta eps / |a|) needs a softening: with an external potential alone
  // the gas steps by its hydrodynamic criteria.
  s.gravity.softening = ph.self_gravity ? params_.gravity.max_physical_baryon_softening : 0.0;
  hydro_ = make_sph_solver(state_.particles.gas, s);
}

void Simulation::prepare_gravity() {
  const auto& g = params_.gravity;
  const auto& ph = params_.physics;
  const auto& ic = params_.initial_conditions;
  if (state_.box.periodic)
    throw InputError(params_.file.string() +
                     ": gravity needs an open box (InitialConditions:periodic: 0); periodic "
                     "gravity comes with the particle-mesh force of the cosmology issue");
  if (state_.box.dimension != 3)
    throw InputError(ic.file_name.string() + ": gravity needs a 3D box (Header:Dimension is " +
                     std::to_string(state_.box.dimension) + ")");
  const auto& p = state_.particles;
  if (p.total_count() == 0)
    throw InputError(ic.file_name.string() + ": the file holds no particles");
  if (ph.self_gravity) {
    if ((p.dark_matter.size() || p.stars.size()) && !(g.max_physical_DM_softening > 0.0))
      throw InputError(params_.file.string() +
                       ": Gravity:max_physical_DM_softening must be > 0 for dark matter and "
                       "stars (the time-step criterion dt = sqrt(2 eta eps / |a|) needs it)");
    if (p.gas.size() && !(g.max_physical_baryon_softening > 0.0))
      throw InputError(params_.file.string() +
                       ": Gravity:max_physical_baryon_softening must be > 0 for gas (the "
                       "time-step criterion dt = sqrt(2 eta eps / |a|) needs it)");
  }
  const auto constants = PhysicalConstants::in_units(params_.internal_units, params_.G_override);
  GravitySolverSettings s;
  s.self_gravity = ph.self_gravity;
  s.gas_from_hydro = hydro_ != nullptr;
  s.forces.G = constants.newton_G;
  s.forces.direct = g.direct;
  s.forces.mac = g.MAC;
  s.forces.theta_cr = g.theta_cr;
  s.forces.epsilon_fmm = g.epsilon_fmm;
  s.forces.order = g.multipole_order;
  s.eta = g.eta;
  s.softening_dark_matter = g.max_physical_DM_softening;
  s.softening_baryons = g.max_physical_baryon_softening;
  s.rebuild_frequency = g.rebuild_frequency;
  s.tree.leaf_size = params_.scheduler.gravity_leaf_size;
  s.tree.task_size = params_.scheduler.cell_split_size;
  const auto& ti = params_.time_integration;
  s.time.timeline = Timeline(ti.time_begin, ti.time_end);
  s.time.dt_min = ti.dt_min;
  s.time.dt_max = ti.dt_max;
  s.time.global_time_step = ti.global_time_step;
  s.time.limiter = false;
  const auto& e = params_.external_potential;
  namespace gr = gravity;
  const double G = constants.newton_G;
  switch (ph.external_potential) {
    case ExternalPotentialChoice::none: break;
    case ExternalPotentialChoice::point_mass:
      s.external.model = gr::PointMassPotential{G * e.mass};
      break;
    case ExternalPotentialChoice::isothermal_sphere:
      s.external.model = gr::IsothermalPotential{e.vrot * e.vrot, e.epsilon * e.epsilon};
      break;
    case ExternalPotentialChoice::hernquist:
      s.external.model = gr::HernquistPotential{G * e.mass, e.scalelength, e.epsilon * e.epsilon};
      break;
    case ExternalPotentialChoice::nfw:
      s.external.model = gr::NFWPotential::from(G, e.M_200, e.concentration,
                                                e.critical_density, e.epsilon);
      break;
  }
  s.external.centre = e.position;
  if (!e.useabspos)
    for (int d = 0; d < 3; ++d) s.external.centre[d] += 0.5 * state_.box.size[d];
  s.external.timestep_mult = e.timestep_mult;
  gravity_ = make_gravity_solver(state_.particles, s);
}

void Simulation::check_enabled_physics() const {
  const auto& ph = params_.physics;
  auto unavailable = [&](const char* key, const char* issue) {
    throw InputError(params_.file.string() + ": Physics:" + key +
                     ": this module is not available in Kestrel yet (" + issue +
                     "); disable it for this scene");
  };
  if (ph.cosmology) unavailable("cosmology", "the cosmology issue");
  if (params_.restarts.enable)
    throw InputError(params_.file.string() +
                     ": Restarts:enable: restart files are not available in Kestrel yet; set "
                     "it to false");
}

namespace {
// x <- x + v dt along the evolved axes, wrapped into a periodic box.
void drift_ballistic(KinematicArrays& p, const Box& box, double dt) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] = box.periodic ? box.wrap(p.x[i] + p.vx[i] * dt, 0) : p.x[i] + p.vx[i] * dt;
    if (box.dimension > 1)
      p.y[i] = box.periodic ? box.wrap(p.y[i] + p.vy[i] * dt, 1) : p.y[i] + p.vy[i] * dt;
    if (box.dimension > 2)
      p.z[i] = box.periodic ? box.wrap(p.z[i] + p.vz[i] * dt, 2) : p.z[i] + p.vz[i] * dt;
  }
}
}  // namespace

void Simulation::drift_collisionless(ParticleStore& particles, double dt) const {
  drift_ballistic(particles.dark_matter, state_.box, dt);
  drift_ballistic(particles.stars, state_.box, dt);
}

void Simulation::drift_all(ParticleStore& particles, double dt) const {
  drift_collisionless(particles, dt);
  drift_ballistic(particles.gas, state_.box, dt);
}

ParticleStore Simulation::predicted_state(double time,
                                          GravityOutputFields* gravity_fields) const {
  ParticleStore copy;
  // With hydrodynamics the solver's predict copies the gas (its arrays are state_'s) itself.
  if (!hydro_) copy.gas = state_.particles.gas;
  copy.dark_matter = state_.particles.dark_matter;
  copy.stars = state_.particles.stars;
  if (gravity_) {
    if (hydro_) hydro_->predict(time, copy.gas);
    gravity_->predict(time, copy, gravity_fields,
                      hydro_ ? std::span<const std::uint32_t>(hydro_->fields().ic_index)
                             : std::span<const std::uint32_t>());
    return copy;
  }
  if (!hydro_) {
    drift_all(copy, time - time_);
    return copy;
  }
  drift_collisionless(copy, time - time_);
  hydro_->predict(time, copy.gas);
  return copy;
}

ConservedQuantities Simulation::totals_at(double time) const {
  if (gravity_ && snapshot_totals_ && snapshot_totals_->state_time == time_ &&
      snapshot_totals_->time == time)
    return snapshot_totals_->totals;  // a full force evaluation saved
  if (gravity_) {
    GravityOutputFields g;
    ConservedQuantities q = conserved_quantities(predicted_state(time, &g));
    q.potential_energy = g.potential_energy;
    return q;
  }
  if (time == time_ && !hydro_) return conserved_quantities(state_.particles);
  if (!hydro_) return conserved_quantities(predicted_state(time));
  // The gas summed by the solver as it predicts it; a copy only of the collisionless particles.
  ConservedQuantities q = hydro_->predicted_totals(time);
  ParticleStore collisionless;
  collisionless.dark_matter = state_.particles.dark_matter;
  collisionless.stars = state_.particles.stars;
  drift_collisionless(collisionless, time - time_);
  add_collisionless_totals(collisionless, q);
  return q;
}

SnapshotContent Simulation::snapshot_content(double time) const {
  SnapshotContent c;
  c.time = time;
  c.box = state_.box;
  c.parameters = &params_;
  c.grid = hydro_ ? hydro_->tree().grid() : grid_;
  c.threads = threads_;
  if (hydro_) {
    const auto& sph = params_.sph;
    const bool sphenix = sph.scheme == SphScheme::sphenix;
    c.hydro_scheme = {
        {"Scheme", std::string(sphenix ? "Kestrel SPH: density-energy with grad-h terms (Price "
                                         "2012) and SPHENIX dissipation (Borrow+ 2022)"
                                       : "Kestrel SPH: density-energy with grad-h terms (Price "
                                         "2012)")},
        {"Viscosity Model",
         std::string(sphenix ? "Signal-velocity viscosity (Monaghan 1997) with a "
                               "simplified Cullen & Dehnen (2010) switch and the Balsara switch"
                             : "Monaghan (1992) with the Balsara (1995) switch")},
        {"Thermal Conductivity Model",
         std::string(sphenix ? "Artificial conduction as in Price (2008) with a Laplacian switch"
                             : "None")},
        {"Kernel function", hydro_->kernel_name()},
        {"Kernel gamma", hydro_->kernel_gamma()},
        {"Kernel eta", sph.resolution_eta},
        {"Kernel target N_ngb", hydro_->target_neighbours()},
        {"Dimension", state_.box.dimension},
        {"Adiabatic index", params_.eos.gamma},
        {"Equation of state", std::string(params_.eos.type == EquationOfStateChoice::isothermal
                                              ? "Isothermal gas"
                                              : "Ideal gas")},
        {"CFL parameter", sph.CFL_condition},
        {"Alpha viscosity", sph.viscosity_alpha},
        {"Beta viscosity", sph.viscosity_beta},
        {"Balsara switch", sph.balsara_switch ? 1 : 0},
        {"XSPH epsilon", sph.xsph_epsilon},
        {"Smoothing length tolerance", sph.h_tolerance},
        {"Max ghost iterations", sph.max_ghost_iterations},
        {"Volume max change time-step", sph.max_volume_change},
        {"Maximal smoothing length [internal units]", sph.h_max}};
    if (sphenix)
      c.hydro_scheme.insert(c.hydro_scheme.end(),
                            {{"Alpha viscosity (min)", sph.viscosity_alpha_min},
                             {"Alpha viscosity (max)", sph.viscosity_alpha_max},
                             {"Viscosity decay length [internal units]", sph.viscosity_length},
                             {"Diffusion alpha", sph.diffusion_alpha},
                             {"Diffusion alpha (min)", sph.diffusion_alpha_min},
                             {"Diffusion alpha (max)", sph.diffusion_alpha_max},
                             {"Diffusion beta", sph.diffusion_beta}});
  } else {
    c.hydro_scheme = {{"Scheme", std::string("None")}};
  }
  if (params_.physics.self_gravity) {
    const auto& g = params_.gravity;
    c.gravity_scheme = {
        {"Scheme", std::string(g.direct ? "Direct summation"
                                        : "Fast multipole method (Cartesian, Dehnen 2014)")},
        {"Multipole order", g.multipole_order},
        {"Multipole acceptance criterion",
         std::string(g.MAC == MultipoleAcceptance::adaptive ? "adaptive" : "geometric")},
        {"Opening angle", g.theta_cr},
        {"Adaptive tolerance (epsilon_fmm)", g.epsilon_fmm},
        {"Time integration eta", g.eta},
        {"Softening kernel", std::string("Cubic spline (M4), support 2.8 epsilon")},
        {"Max physical DM softening length (Plummer equivalent) [internal units]",
         g.max_physical_DM_softening},
        {"Max physical baryon softening length (Plummer equivalent) [internal units]",
         g.max_physical_baryon_softening},
        {"Tree rebuild frequency", g.rebuild_frequency}};
  } else {
    c.gravity_scheme = {{"Scheme", std::string("None")}};
  }
  c.subgrid_scheme = {{"Cooling Model", std::string("None")},
                      {"Chemistry Model", std::string("None")},
                      {"Entropy floor", std::string("None")},
                      {"Feedback Model", std::string("None")},
                      {"Tracers", std::string("None")}};
  const auto& ph = params_.physics;
  c.policy = {{"hydro", ph.hydro == HydroChoice::sph},
              {"self gravity", ph.self_gravity},
              {"external gravity", ph.external_potential != ExternalPotentialChoice::none},
              {"cosmological integration", ph.cosmology},
              {"cooling", 0},
              {"star formation", 0},
              {"time-step limiter", params_.time_integration.time_step_limiter},
              {"mpi", 0},
              {"stars", 0}};
  return c;
}

namespace {
// Top-level cell counts and offsets of particles that are already in tree order.
CellOccupancy occupancy_from_tree(const CellTree& tree, const KinematicArrays& p) {
  const int n = tree.grid().cell_count();
  CellOccupancy occ;
  occ.counts.resize(n);
  occ.offsets.resize(n);
  occ.min_position.resize(n);
  occ.max_position.resize(n);
  for (int c = 0; c < n; ++c) {
    const TreeNode& node = tree.nodes()[c];
    occ.offsets[c] = node.begin;
    occ.counts[c] = node.end - node.begin;
    std::array<double, 3> lo = tree.grid().centre(c), hi = lo;
    for (std::int32_t i = node.begin; i < node.end; ++i) {
      const std::array<double, 3> x{p.x[i], p.y[i], p.z[i]};
      for (int d = 0; d < 3; ++d) {
        lo[d] = i == node.begin ? x[d] : std::min(lo[d], x[d]);
        hi[d] = i == node.begin ? x[d] : std::max(hi[d], x[d]);
      }
    }
    occ.min_position[c] = lo;
    occ.max_position[c] = hi;
  }
  return occ;
}
}  // namespace

void Simulation::write_snapshot_at(double time) {
  GravityOutputFields gravity_fields;
  ParticleStore copy = predicted_state(time, gravity_ ? &gravity_fields : nullptr);
  std::array<std::vector<double>, 3> hydro_acceleration;  // viewed by the content till written
  if (gravity_) {  // for a statistics output at the same time (totals_at)
    ConservedQuantities q = conserved_quantities(copy);
    q.potential_energy = gravity_fields.potential_energy;
    snapshot_totals_ = SnapshotTotals{time_, time, q};
  }
  SnapshotContent content = snapshot_content(time);
  // Potentials and accelerations of every particle that feels gravity.
  auto add_gravity_fields = [&](SnapshotParticleType& t) {
    if (!gravity_) return;
    for (auto& f : gravity_output_fields(gravity_fields.of(t.type)))
      t.fields.push_back(std::move(f));
  };
  if (copy.gas.size()) {
    SnapshotParticleType t{.type = ParticleType::gas};
    if (hydro_) {
      // Already in tree order, which starts with the top-level cells.
      t.cells = occupancy_from_tree(hydro_->tree(), copy.gas);
      t.fields = gas_output_fields(copy.gas);
      // The solver's own arrays, in the order of copy.gas (nothing of them is predicted);
      // HydroAccelerations is the hydrodynamic part only.
      const SphFields& fields = hydro_->fields();
      if (fields.has_gravity()) {
        const std::array<const std::vector<double>*, 3> total{&fields.ax, &fields.ay, &fields.az};
        const std::array<const std::vector<double>*, 3> gravity{
            &fields.gravity_ax, &fields.gravity_ay, &fields.gravity_az};
        for (int d = 0; d < 3; ++d) {
          hydro_acceleration[d].resize(fields.size());
          for (std::size_t i = 0; i < fields.size(); ++i)
            hydro_acceleration[d][i] = (*total[d])[i] - (*gravity[d])[i];
        }
      }
      const auto output = fields.has_gravity()
                              ? sph_output_fields(fields, {hydro_acceleration[0],
                                                           hydro_acceleration[1],
                                                           hydro_acceleration[2]})
                              : sph_output_fields(fields);
      for (auto& f : output) t.fields.push_back(std::move(f));
      add_gravity_fields(t);
    } else {
      SortedWithGravity<GasParticles> both{copy.gas, gravity_ ? &gravity_fields.gas : nullptr};
      t.cells = sort_into_cells(content.grid, both);
      t.fields = gas_output_fields(copy.gas);
      add_gravity_fields(t);
    }
    content.types.push_back(std::move(t));
  }
  for (auto [type, arrays] : {std::pair{ParticleType::dark_matter, &copy.dark_matter},
                              std::pair{ParticleType::stars, &copy.stars}}) {
    if (!arrays->size()) continue;
    SnapshotParticleType t{.type = type};
    SortedWithGravity<CollisionlessParticles> both{*arrays,
                                                   gravity_ ? &gravity_fields.of(type) : nullptr};
    t.cells = sort_into_cells(content.grid, both);
    t.fields = kinematic_output_fields(*arrays);
    add_gravity_fields(t);
    content.types.push_back(std::move(t));
  }
  const auto path = snapshot_path(params_.snapshots, next_snapshot_number_++);
  write_snapshot(path, content);
  std::cout << "  snapshot " << path.string() << " written at t = " << time << "\n";
}

HydroGas Simulation::gas_for_gravity(IntegerTime ti, bool all_active) {
  const Timeline timeline(params_.time_integration.time_begin, params_.time_integration.time_end);
  hydro_->take_changed_trajectories(timeline.physical_time(ti), gas_changed_);
  if (all_active) {
    gas_active_.resize(state_.particles.gas.size());
    std::iota(gas_active_.begin(), gas_active_.end(), std::uint32_t{0});
  } else if (hydro_->current_time() == ti) {  // inside the SPH step to ti
    hydro_->active_particles(gas_active_);
  } else {  // no gas particle's step ends at ti unless the SPH solver steps to it
    gas_active_.clear();
  }
  const auto a = hydro_->gravity_accelerations();
  return HydroGas{&gas_changed_, hydro_->fields().ic_index, gas_active_, a[0], a[1], a[2]};
}

RunSummary Simulation::run(std::optional<long> task_dump_step) {
  const auto start = Clock::now();
  const auto& ti_params = params_.time_integration;
  std::cout << run_banner(params_, state_, threads_) << std::endl;

  if (!params_.snapshots.subdir.empty())
    std::filesystem::create_directories(params_.snapshots.subdir);
  write_used_parameters(params_, "used_parameters.yml");
  StepLog step_log(params_.statistics.timestep_file_name + ".txt");
  StatisticsLog statistics(params_.statistics.energy_file_name + ".txt",
                           params_.internal_units);

  const auto& sp = params_.snapshots;
  const double t_begin = ti_params.time_begin, t_end = ti_params.time_end;
  OutputSchedule snapshots =
      sp.output_list_on ? OutputSchedule::listed(sp.output_times, t_begin, t_end)
                        : OutputSchedule::regular(sp.time_first, sp.delta_time, t_begin, t_end);
  OutputSchedule stats = OutputSchedule::regular(params_.statistics.time_first,
                                                 params_.statistics.delta_time, t_begin, t_end);

  RunSummary summary;
  // Outputs due before `t` (strictly, or up to and including it at a step's end) are written
  // from the state at time_ advanced to their time.
  auto outputs_before = [&](double t, bool inclusive) {
    auto due = [&](double when) { return inclusive ? when <= t : when < t; };
    while (due(stats.next()) || due(snapshots.next())) {
      // At the same time the snapshot goes first: its totals serve the statistics.
      if (stats.next() < snapshots.next()) {
        statistics.write(summary.steps, stats.next(), totals_at(stats.next()));
        stats.advance();
      } else {
        write_snapshot_at(snapshots.next());
        ++summary.snapshots_written;
        snapshots.advance();
      }
    }
  };

  if (gravity_) {  // first: the gas's first forces include gravity
    const auto init_start = Clock::now();
    if (hydro_) {
      const HydroGas gas = gas_for_gravity(0, true);
      gravity_->initialise(&gas);
    } else {
      gravity_->initialise();
    }
    std::cout << "  initial gravity (" << gravity_->description()
              << "): " << format_duration(seconds_since(init_start)) << "\n";
  }
  if (hydro_) {
    const auto init_start = Clock::now();
    hydro_->initialise();
    std::cout << "  initial densities and forces: " << format_duration(seconds_since(init_start))
              << ", " << hydro_->tree().task_cells().size() << " task cells, "
              << hydro_->tree().leaves().size() << " leaves\n";
  }
  std::cout << StepLog::header() << "\n";
  outputs_before(time_, true);
  // The task times of the steps only: those of the initialisation left out.
  const TaskTimes hydro_times_at_start = hydro_ ? hydro_->task_times() : TaskTimes{};
  const TaskTimes gravity_times_at_start = gravity_ ? gravity_->own_graph_times() : TaskTimes{};
  const double rebuild_seconds_at_start = hydro_ ? hydro_->rebuild_seconds() : 0.0;
  const std::int64_t rebuilds_at_start = hydro_ ? hydro_->rebuild_count() : 0;
  double steps_wall = 0.0;

  const Timeline timeline(t_begin, t_end);
  IntegerTime ti = 0;
  auto last_progress = Clock::now();
  // Without forces the collisionless particles only drift: the step is dt_max.
  const int ballistic_bin = std::max(timeline.bin_for_time_step(ti_params.dt_max), 0);
  while (ti < max_integer_time) {
    const auto step_start = Clock::now();
    const IntegerTime ti_next =
        hydro_ && gravity_ ? std::min(hydro_->next_end(), gravity_->next_end())
        : hydro_           ? hydro_->next_end()
        : gravity_         ? gravity_->next_end()
                           : ti + ticks_of_bin(std::min(ballistic_bin, largest_bin_allowed_at(ti)));
    const double t_next = timeline.physical_time(ti_next);
    const double dt = t_next - time_;
    outputs_before(t_next, false);

    const std::int64_t step = summary.steps + 1;
    StepRecord r{.step = step, .dt = dt, .min_bin = max_time_bin, .max_bin = 0};
    // A solver's step statistics into the step's record (both solvers' in a step of the two).
    auto add_to_record = [&r](const StepStatistics& s) {
      if (s.active) {
        r.min_bin = std::min(r.min_bin, s.min_bin);
        r.max_bin = std::max(r.max_bin, s.max_bin);
      }
      r.updates += s.active;
      r.rebuilt = r.rebuilt || s.rebuilt;
      r.interactions += s.interactions;
    };
    if (hydro_ && gravity_) {
      if (hydro_->next_end() == ti_next) {
        // One graph: the gravity tasks (for the active gas and the particles the gravity
        // solver kicks itself) run in the SPH step's graph, alongside its density and force
        // tasks; the SPH second half kicks wait for them. The gas is taken once the SPH step
        // has drifted (and rebuilt, which reorders it).
        HydroGas gas;
        const HydroSolver::CoScheduledTasks gravity_tasks = [&](TaskGraph& graph) {
          gas = gas_for_gravity(ti_next, false);
          gravity_->begin_step(step, ti_next, &gas);
          return gravity_->add_step_tasks(graph);
        };
        if (task_dump_step && *task_dump_step == step)
          hydro_->dump_next_step("task_dump_step_" + std::to_string(step));
        hydro_->step(step, gravity_tasks);
        gravity_->finish_step();
        add_to_record(gravity_->last_step());
        add_to_record(hydro_->last_step());
      } else {  // only collisionless particles are due: gravity alone
        const HydroGas gas = gas_for_gravity(ti_next, false);
        gravity_->step_to(step, ti_next, &gas);
        add_to_record(gravity_->last_step());
      }
    } else if (hydro_) {
      if (task_dump_step && *task_dump_step == step)
        hydro_->dump_next_step("task_dump_step_" + std::to_string(step));
      hydro_->step(step);
      drift_collisionless(state_.particles, dt);
      add_to_record(hydro_->last_step());
    } else if (gravity_) {
      gravity_->step(step);
      add_to_record(gravity_->last_step());
    } else {
      drift_all(state_.particles, dt);
      r.min_bin = r.max_bin = std::min(ballistic_bin, largest_bin_allowed_at(ti));
      r.updates = state_.particles.total_count();
    }
    ti = ti_next;
    time_ = t_next;
    summary.steps = step;
    summary.particle_updates += r.updates;
    r.time = time_;
    r.wall_ms = 1e3 * seconds_since(step_start);
    steps_wall += 1e-3 * r.wall_ms;
    step_log.write(r);
    std::cout << StepLog::format(r) << "\n";
    outputs_before(time_, true);
    if (seconds_since(last_progress) > 10.0) {
      last_progress = Clock::now();
      const double done = (time_ - t_begin) / (t_end - t_begin);
      const double elapsed = seconds_since(start);
      std::cout << "  progress: " << 100.0 * done << " % of the time span, elapsed "
                << format_duration(elapsed) << ", ETA "
                << format_duration(elapsed * (1.0 - done) / std::max(done, 1e-12)) << "\n";
    }
  }
  summary.wall_seconds = seconds_since(start);
  const double all_every_step =
      static_cast<double>(summary.steps) * static_cast<double>(state_.particles.total_count());
  std::cout << "Run finished: " << summary.steps << " steps, " << summary.particle_updates
            << " particle updates (" << percent(static_cast<double>(summary.particle_updates),
                                                all_every_step)
            << " of particles x steps), " << summary.snapshots_written << " snapshots";
  if (hydro_) std::cout << ", " << hydro_->rebuild_count() << " tree rebuilds";
  if (gravity_) std::cout << ", " << gravity_->rebuild_count() << " gravity tree rebuilds";
  std::cout << ", " << format_duration(summary.wall_seconds) << " wall time.\n";
  if (!hydro_ && !gravity_) return summary;  // no tasks: no task times
  TaskTimes times;
  if (hydro_) times.add(hydro_->task_times().since(hydro_times_at_start));
  if (gravity_) times.add(gravity_->own_graph_times().since(gravity_times_at_start));
  std::optional<std::pair<std::int64_t, double>> rebuilds;
  if (hydro_)
    rebuilds = {hydro_->rebuild_count() - rebuilds_at_start,
                hydro_->rebuild_seconds() - rebuild_seconds_at_start};
  const std::string shares =
      write_task_times("task_times.txt", times, rebuilds, steps_wall, threads_, summary.steps);
  if (!shares.empty())
    std::cout << "Steps' thread time: " << shares << " (task_times.txt).\n";
  return summary;
}

int kestrel_main(int argc, char** argv) {
  try {
    const auto cl = parse_command_line(argc, argv);
    if (!cl) return 0;
    RunParameters params = read_parameters(cl->parameter_file, cl->overrides);
    const int threads =
        cl->threads > 0 ? cl->threads : tbb::info::default_concurrency();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    Simulation sim(std::move(params), threads);
    if (cl->dry_run) {
      std::cout << run_banner(sim.parameters(), sim.state(), threads) << "\n"
                << "Dry run: the parameter file " << cl->parameter_file.string()
                << " and the initial conditions "
                << sim.parameters().initial_conditions.file_name.string()
                << " are valid. Nothing was written.\n";
      return 0;
    }
    sim.run(cl->task_dump_step);
    return 0;
  } catch (const InputError& e) {
    std::cerr << "kestrel: error: " << e.what() << std::endl;
    return 1;
  } catch (const PhysicsError& e) {
    std::cerr << "kestrel: physics error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "kestrel: fatal: " << e.what() << std::endl;
    return 3;
  }
}

}  // namespace kestrel
