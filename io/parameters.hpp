// Every run-time parameter of a Kestrel run, in typed structs filled once from the YAML file.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "core/units.hpp"
#include "physics/gravity/gravity_parameters.hpp"
#include "physics/hydro/sph_parameters.hpp"
#include "physics/physics_switches.hpp"

namespace kestrel {

struct MetaDataParameters {
  std::string run_name = "Untitled Kestrel simulation";
};

struct TimeIntegrationParameters {
  double time_begin = 0.0;
  double time_end = 0.0;
  double dt_min = 0.0;
  double dt_max = 0.0;
  bool time_step_limiter = true;
  // The largest ratio of neighbours' steps the limiter allows: a power of two, 4 as in SWIFT
  // (bins differ by at most 2); 2 gives about the same accuracy as 4 with the default wake-up
  // in the 64^3 Sedov blast, for 19 % more updates (docs/accuracy.md).
  int time_step_limiter_ratio = 4;
  // A sleeping particle whose step is more than this many times an active neighbour's new
  // step is woken: a power of two, at most time_step_limiter_ratio. 2 rather than 4 (SWIFT's,
  // the same as the ratio) in the 64^3 Sedov blast: L1_rho 0.2098 against 0.2112 (one global
  // step: 0.2090), the largest energy error 1.3e-3 against 1.9e-3, for 9 % more updates
  // (docs/accuracy.md; measured with the plain kick, before neighbour_consistent_kick).
  int time_step_limiter_wake_up_ratio = 2;
  // With individual steps, a particle's second half kick takes each pair with a neighbour of
  // shorter step as that neighbour took it during the step (docs/physics.md, "Neighbour-
  // consistent kick"): at 128^3 the Sedov blast's largest energy error 8.4e-4 instead of
  // 2.5e-3, for 13 % more wall time at 64^3 (docs/accuracy.md, docs/performance.md).
  bool neighbour_consistent_kick = true;
  bool global_time_step = false;
};

struct SnapshotParameters {
  std::string basename = "snapshot";
  std::string subdir;                  // written under this directory when not empty
  double time_first = 0.0;
  double delta_time = 0.0;
  bool output_list_on = false;
  std::filesystem::path output_list;   // file with one output time per line
  std::vector<double> output_times;    // read from output_list at start-up
  int compression = 0;                 // gzip level 0-9
  UnitSystem units;                    // snapshot units (default: the internal ones)
};

struct StatisticsParameters {
  double delta_time = 0.0;
  double time_first = 0.0;
  std::string energy_file_name = "statistics";
  std::string timestep_file_name = "timesteps";
};

struct InitialConditionsParameters {
  std::filesystem::path file_name;
  bool periodic = true;
  bool cleanup_h_factors = false;
  bool cleanup_velocity_factors = false;
  bool cleanup_smoothing_lengths = false;
  int replicate = 1;
  std::array<double, 3> shift{0.0, 0.0, 0.0};
  double smoothing_length_scaling = 1.0;
  bool remap_ids = false;
};

struct SchedulerParameters {
  int cell_split_size = 400;     // particles per task cell (the unit of scheduling)
  int max_top_level_cells = 12;  // per axis
  int leaf_size = 48;            // particles per leaf of the neighbour loops (Kestrel's own key)
  int gravity_leaf_size = 32;    // particles per leaf of the gravity octree (Kestrel's own key)
};

struct RestartParameters {
  bool enable = false;
  std::string subdir = "restart";
  std::string basename = "kestrel";
  double delta_hours = 5.0;
  int stop_steps = 100;
  double max_run_time = 3.40282347e+38;
};

// One value the run used, for used_parameters.yml and the snapshots' Parameters group.
struct UsedParameter {
  std::string section, key;
  std::string value;        // as YAML text
  bool is_default = false;  // not in the file: the default was used
  bool ignored = false;     // a SWIFT key Kestrel accepts but that has no effect here
  bool is_text = false;     // a string value (quoted when written as YAML)
};

struct RunParameters {
  std::filesystem::path file;  // the parameter file
  MetaDataParameters meta_data;
  UnitSystem internal_units;
  double G_override = 0.0;  // PhysicalConstants:G, 0 when not given
  PhysicsSwitches physics;
  TimeIntegrationParameters time_integration;
  SnapshotParameters snapshots;
  StatisticsParameters statistics;
  SphParameters sph;
  EquationOfStateParameters eos;
  GravityParameters gravity;
  ExternalPotentialParameters external_potential;
  CosmologyParameters cosmology;
  InitialConditionsParameters initial_conditions;
  SchedulerParameters scheduler;
  RestartParameters restarts;

  std::vector<UsedParameter> used;  // every key read, in file order of sections
};

// A command-line override "-P Section:key:value".
struct ParameterOverride {
  std::string section, key, value;
};
ParameterOverride parse_override(const std::string& text);  // throws InputError

// Reads and checks the whole parameter file; throws InputError naming the file and the key on
// a YAML syntax error, an unknown or misspelt key, a wrong type, an out-of-range value or a
// missing required key.
RunParameters read_parameters(const std::filesystem::path& file,
                              const std::vector<ParameterOverride>& overrides = {});

// Writes every used value as YAML, defaults and ignored keys marked by comments.
void write_used_parameters(const RunParameters& params, const std::filesystem::path& file);

}  // namespace kestrel
