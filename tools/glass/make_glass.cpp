// kestrel-make-glass: a glass-like particle load in the periodic unit box, made by relaxing a
// random load with Kestrel's own SPH forces (isothermal gas, equal masses) and a velocity damping
// v <- v exp(-dt / tau), until the rms SPH density scatter falls below a tolerance.
//
// A glass has no preferred directions (unlike a lattice) and far less density noise than a
// random load; SWIFT's examples tile glass files into their initial conditions the same way
// (White 1996, "Formation and evolution of galaxies", Les Houches, makes the first such loads
// with gravity reversed; SPH codes use the pressure force instead).
#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <random>
#include <stdexcept>
#include <span>
#include <string>
#include <vector>

#include "domain/particle_fields.hpp"
#include "domain/top_level_grid.hpp"
#include "io/snapshot.hpp"
#include "tasks/sph_solver.hpp"

using namespace kestrel;

namespace {

struct GlassOptions {
  int n = 16;                 // particles per dimension: N = n^dim
  int dim = 3;
  int steps = 2000;           // step limit
  double tolerance = 0.005;   // stop when the rms of rho / <rho> - 1 is below this
  std::uint64_t seed = 1;
  std::filesystem::path output = "glass.hdf5";
  double damping_time = 1.0;  // tau, in sound-crossing times of one mean spacing
  double cfl = 0.2;           // SPH:CFL_condition of the relaxation
  double eta = 1.2348;        // SPH:resolution_eta (h = eta (m/rho)^(1/nu))
  double min_separation = 0.5;  // of the random load, in mean spacings (0: Poisson)
  int threads = 0;            // 0: all cores
  int report_every = 50;      // print the scatter every this many steps (0: never)
  bool check = false;         // exit with status 3 unless the tolerance was reached
};

// The density noise of a particle load: rho / <rho> - 1 over all particles.
struct DensityScatter {
  double rms = 0.0;
  double max_abs = 0.0;
  double mean = 0.0;  // <rho>
};

DensityScatter density_scatter(const std::vector<double>& rho) {
  DensityScatter s;
  for (double r : rho) s.mean += r;
  s.mean /= static_cast<double>(rho.size());
  double sum2 = 0.0;
  for (double r : rho) {
    const double d = r / s.mean - 1.0;
    sum2 += d * d;
    s.max_abs = std::max(s.max_abs, std::abs(d));
  }
  s.rms = std::sqrt(sum2 / static_cast<double>(rho.size()));
  return s;
}

std::size_t particle_count(const GlassOptions& o) {
  std::size_t n = 1;
  for (int d = 0; d < o.dim; ++d) n *= static_cast<std::size_t>(o.n);
  return n;
}

// Mean inter-particle spacing in the unit box, N^(-1/dim).
double mean_spacing(const GlassOptions& o) { return 1.0 / o.n; }

// Periodic distance squared in the unit box, over the first `dim` coordinates.
double periodic_distance_squared(const std::array<double, 3>& a, const std::array<double, 3>& b,
                                 int dim) {
  double r2 = 0.0;
  for (int d = 0; d < dim; ++d) {
    double dx = std::abs(a[d] - b[d]);
    dx = std::min(dx, 1.0 - dx);
    r2 += dx * dx;
  }
  return r2;
}

// Random positions in the first `dim` coordinates with no two closer than `d_min` (random
// sequential addition: uniform candidates, rejected when too close to an accepted one). With
// d_min = 0 this is a Poisson load. A hard core matters in 1D and 2D: there a Poisson load has
// many near-coincident pairs, and the cubic spline, whose gradient vanishes at r = 0, does not
// push them apart, so they grow into clumps instead of relaxing.
std::vector<std::array<double, 3>> hard_core_positions(const GlassOptions& o, double d_min) {
  const std::size_t n = particle_count(o);
  // A grid of cells no smaller than d_min, so only the 3^dim cells around a candidate matter.
  const int cells =
      d_min > 0.0 ? std::clamp(static_cast<int>(std::min(1.0 / d_min, 1e6)), 1, o.n) : 1;
  std::size_t cell_count = 1;
  for (int d = 0; d < o.dim; ++d) cell_count *= static_cast<std::size_t>(cells);
  std::vector<std::vector<std::uint32_t>> members(cell_count);
  auto cell_coordinates = [&](const std::array<double, 3>& p) {
    std::array<int, 3> c{0, 0, 0};
    for (int d = 0; d < o.dim; ++d) c[d] = std::min(cells - 1, static_cast<int>(p[d] * cells));
    return c;
  };
  auto flat = [&](std::array<int, 3> c) {
    std::size_t k = 0;
    for (int d = o.dim - 1; d >= 0; --d)
      k = k * static_cast<std::size_t>(cells) +
          static_cast<std::size_t>((c[d] % cells + cells) % cells);
    return k;
  };
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<std::array<double, 3>> pos;
  pos.reserve(n);
  const double d2_min = d_min * d_min;
  const int reach_y = o.dim > 1 ? 1 : 0, reach_z = o.dim > 2 ? 1 : 0;
  std::size_t tries = 0;
  while (pos.size() < n) {
    if (++tries > 1000 * n)
      throw std::runtime_error("could not place " + std::to_string(n) +
                               " particles with the minimum separation; lower it");
    std::array<double, 3> p{uniform(rng), o.dim > 1 ? uniform(rng) : 0.0,
                            o.dim > 2 ? uniform(rng) : 0.0};
    const std::array<int, 3> c = cell_coordinates(p);
    auto too_close = [&] {
      for (int a = -1; a <= 1; ++a)
        for (int b = -reach_y; b <= reach_y; ++b)
          for (int e = -reach_z; e <= reach_z; ++e)
            for (std::uint32_t j : members[flat({c[0] + a, c[1] + b, c[2] + e})])
              if (periodic_distance_squared(p, pos[j], o.dim) < d2_min) return true;
      return false;
    };
    if (d_min > 0.0 && too_close()) continue;
    members[flat(c)].push_back(static_cast<std::uint32_t>(pos.size()));
    pos.push_back(p);
  }
  return pos;
}

// The random load at rest: equal masses 1/N (so <rho> = 1), u = 1, h from the mean density.
GasParticles random_load(const GlassOptions& o) {
  const auto pos = hard_core_positions(o, o.min_separation * mean_spacing(o));
  const std::size_t n = pos.size();
  GasParticles gas;
  gas.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    gas.x[i] = pos[i][0];
    gas.y[i] = pos[i][1];
    gas.z[i] = pos[i][2];
    gas.vx[i] = gas.vy[i] = gas.vz[i] = 0.0;
    gas.mass[i] = 1.0 / static_cast<double>(n);
    gas.id[i] = i + 1;
    gas.h[i] = o.eta * mean_spacing(o);
    gas.u[i] = 1.0;
  }
  return gas;
}

Box unit_box(int dim) {
  Box box;
  box.size = {1.0, 1.0, 1.0};
  box.periodic = true;
  box.dimension = dim;
  return box;
}

SphSolverSettings relaxation_settings(const GlassOptions& o) {
  SphSolverSettings s;
  s.sph.resolution_eta = o.eta;
  s.sph.CFL_condition = o.cfl;
  s.eos.type = EquationOfStateChoice::isothermal;
  s.eos.gamma = 5.0 / 3.0;
  s.eos.u_isothermal = 1.0;  // uniform pressure P = (gamma - 1) rho u: only rho varies
  s.box = unit_box(o.dim);
  // h iterations in a random load can settle on a tight clump of a few particles; the
  // relaxation spreads such clumps, so the solver must not stop on them.
  s.min_neighbours = 1;
  // Relaxation is one global step after another; the timeline only has to be long enough
  // for o.steps steps of the sound crossing of a few particle spacings.
  s.time.global_time_step = true;
  s.time.timeline = Timeline(0.0, 1e3 * o.steps * mean_spacing(o) / s.eos.sound_speed(1.0));
  // As kestrel sets them from its default Scheduler parameters.
  s.tree.task_cell_size = 400;
  s.tree.leaf_size = 48;
  return s;
}

struct RelaxResult {
  DensityScatter before, after;
  int steps = 0;
  bool converged = false;
  std::vector<double> rho;  // final densities, in the order of `gas`
};

// Kick-drift-kick steps of the SPH solver at its own time step, each followed by the damping.
RelaxResult relax(GasParticles& gas, const GlassOptions& o) {
  const SphSolverSettings settings = relaxation_settings(o);
  auto solver = make_sph_solver(gas, settings);
  solver->initialise();
  RelaxResult r;
  r.before = density_scatter(solver->fields().rho);
  r.after = r.before;
  const double c = settings.eos.sound_speed(1.0);
  const double tau = o.damping_time * mean_spacing(o) / c;
  std::printf("random load: %zu particles, rms density scatter %.5f (max %.4f); sound speed %.4f,"
              " damping time %.4g\n",
              gas.size(), r.before.rms, r.before.max_abs, c, tau);
  double t = 0.0;
  while (r.after.rms >= o.tolerance && r.steps < o.steps) {
    const double t_before = settings.time.timeline.physical_time(solver->current_time());
    solver->step(r.steps + 1);
    const double dt = settings.time.timeline.physical_time(solver->current_time()) - t_before;
    ++r.steps;
    t += dt;
    const double damping = std::exp(-dt / tau);
    for (std::size_t i = 0; i < gas.size(); ++i) {
      gas.vx[i] *= damping;
      gas.vy[i] *= damping;
      gas.vz[i] *= damping;
    }
    r.after = density_scatter(solver->fields().rho);
    if (o.report_every > 0 && r.steps % o.report_every == 0)
      std::printf("  step %5d  t = %.4f  rms density scatter %.5f (max %.4f)\n", r.steps, t,
                  r.after.rms, r.after.max_abs);
  }
  r.converged = r.after.rms < o.tolerance;
  r.rho = solver->fields().rho;
  return r;
}

// The glass file's particles: the IC fields and the final SPH density (for checks).
struct GlassParticles : GasParticles {
  std::vector<double> rho;

  template <class F>
  void for_each_array(F&& f) {
    GasParticles::for_each_array(f);
    f(rho);
  }
};

OutputField real_field(const char* name, const char* description, Dimensions d,
                       std::vector<std::span<const double>> components) {
  OutputField f;
  f.name = name;
  f.description = description;
  f.dimensions = d;
  f.real_components = std::move(components);
  return f;
}

// Writes the glass as a SWIFT-layout IC file (also a valid Kestrel snapshot): unit box,
// Coordinates in [0, 1), Velocities 0, Masses 1/N, SmoothingLength(s), InternalEnergy = 1,
// ParticleIDs 1..N in file order, and Densities.
void write_glass(const std::filesystem::path& path, const GasParticles& gas,
                 const std::vector<double>& rho, const GlassOptions& o) {
  const Box box = unit_box(o.dim);
  GlassParticles out;
  static_cast<GasParticles&>(out) = gas;
  out.rho = rho;
  for (std::size_t i = 0; i < out.size(); ++i) {
    out.x[i] = box.wrap(out.x[i], 0);
    out.y[i] = o.dim > 1 ? box.wrap(out.y[i], 1) : 0.0;
    out.z[i] = o.dim > 2 ? box.wrap(out.z[i], 2) : 0.0;
    out.vx[i] = out.vy[i] = out.vz[i] = 0.0;
    out.u[i] = 1.0;
  }
  const TopLevelGrid grid = TopLevelGrid::make(box, 0.0, 8);
  const CellOccupancy cells = sort_into_cells(grid, out);
  for (std::size_t i = 0; i < out.size(); ++i) out.id[i] = i + 1;

  RunParameters params;
  params.meta_data.run_name = "Kestrel glass " + std::to_string(o.n) + "^" +
                              std::to_string(o.dim);
  SnapshotContent content;
  content.box = box;
  content.parameters = &params;
  content.grid = grid;
  content.policy = {{"hydro", 1}};
  content.hydro_scheme = {{"Scheme", std::string("Kestrel glass relaxation (isothermal SPH)")},
                          {"Kernel eta", o.eta},
                          {"Dimension", o.dim}};
  SnapshotParticleType t;
  t.type = ParticleType::gas;
  t.fields = gas_output_fields(out);
  t.fields.push_back(real_field("Densities", "SPH densities of the particles in the glass",
                                dimension::density, {out.rho}));
  t.cells = cells;
  content.types.push_back(std::move(t));
  write_snapshot(path, content);
}

}  // namespace

int main(int argc, char** argv) {
  GlassOptions o;
  CLI::App app{"Makes a glass-like particle load in the periodic unit box by relaxing a random "
               "load with Kestrel's SPH forces and a velocity damping.",
               "kestrel-make-glass"};
  app.add_option("--n", o.n, "particles per dimension (N = n^dim)")
      ->check(CLI::Range(2, 1 << 20))
      ->capture_default_str();
  app.add_option("--dim", o.dim, "dimension")->check(CLI::IsMember({1, 2, 3}))
      ->capture_default_str();
  app.add_option("--steps", o.steps, "largest number of relaxation steps")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--tolerance", o.tolerance,
                 "stop when the rms of rho/<rho> - 1 is below this")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--seed", o.seed, "seed of the random load")->capture_default_str();
  app.add_option("--output,-o", o.output, "IC file to write")->capture_default_str();
  app.add_option("--damping-time", o.damping_time,
                 "damping time tau of v <- v exp(-dt/tau), in sound-crossing times of a spacing")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--cfl", o.cfl, "CFL factor of the relaxation steps")
      ->check(CLI::Range(1e-3, 1.0))
      ->capture_default_str();
  app.add_option("--min-separation", o.min_separation,
                 "smallest distance between particles of the random load, in mean spacings "
                 "(0: a Poisson load)")
      ->check(CLI::Range(0.0, 0.7))
      ->capture_default_str();
  app.add_option("--eta", o.eta, "SPH resolution_eta")->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--threads", o.threads, "worker threads (0: all cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--report-every", o.report_every, "print the scatter every this many steps")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--check", o.check,
               "exit with status 3 (after writing the file) unless the tolerance was reached");
  CLI11_PARSE(app, argc, argv);

  try {
    std::unique_ptr<tbb::global_control> threads;
    if (o.threads > 0)
      threads = std::make_unique<tbb::global_control>(
          tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(o.threads));
    const auto start = std::chrono::steady_clock::now();
    GasParticles gas = random_load(o);
    const RelaxResult r = relax(gas, o);
    write_glass(o.output, gas, r.rho, o);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%s: %zu particles (%d^%d), %d steps, %.1f s; rms density scatter %.5f -> "
                "%.5f (max |rho/<rho> - 1| %.4f -> %.4f)%s\n",
                o.output.string().c_str(), gas.size(), o.n, o.dim, r.steps, wall, r.before.rms,
                r.after.rms, r.before.max_abs, r.after.max_abs,
                r.converged ? "" : ", tolerance NOT reached");
    if (o.check && !r.converged) {
      std::fprintf(stderr,
                   "kestrel-make-glass: check failed: rms density scatter %.5f is not below "
                   "the tolerance %.5f after %d steps\n",
                   r.after.rms, o.tolerance, r.steps);
      return 3;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kestrel-make-glass: error: %s\n", e.what());
    return 1;
  }
}
