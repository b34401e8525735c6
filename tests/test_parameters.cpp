// The parameter file: SWIFT-style keys into typed structs, and every error message.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/parameters.hpp"

using namespace kestrel;
namespace fs = std::filesystem;

namespace {

// A SWIFT hydro-test parameter file (SodShock_3D's shape) with the one section Kestrel adds.
const char* swift_sod = R"(
MetaData:
  run_name: Sod shock 3D

InternalUnitSystem:
  UnitMass_in_cgs:     1   # Grams
  UnitLength_in_cgs:   1   # Centimeters
  UnitVelocity_in_cgs: 1   # Centimeters per second
  UnitCurrent_in_cgs:  1   # Amperes
  UnitTemp_in_cgs:     1   # Kelvin

TimeIntegration:
  time_begin: 0.    # The starting time of the simulation (in internal units).
  time_end:   0.2   # The end time of the simulation (in internal units).
  dt_min:     1e-7  # The minimal time-step size of the simulation (in internal units).
  dt_max:     1e-2  # The maximal time-step size of the simulation (in internal units).

Snapshots:
  basename:            sodShock # Common part of the name of output files
  time_first:          0.       # Time of the first output (in internal units)
  delta_time:          0.2      # Time difference between consecutive outputs (in internal units)
  compression:         1

Statistics:
  delta_time:          1e-2 # Time between statistics output

SPH:
  resolution_eta:        1.2348   # Target smoothing length in units of the mean inter-particle separation
  CFL_condition:         0.1      # Courant-Friedrich-Levy condition for time integration.

InitialConditions:
  file_name:  ./sodShock.hdf5       # The file to read
  periodic:   1

Scheduler:
  tasks_per_cell: 64

Physics:
  hydro: sph
)";

class ParameterFileTest : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("kestrel_params_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }

  fs::path write(const std::string& text, const std::string& name = "params.yml") {
    const fs::path p = dir / name;
    std::ofstream(p) << text;
    return p;
  }
  // The message of the InputError that reading `text` throws ("" if none).
  std::string error_of(const std::string& text, std::vector<ParameterOverride> o = {}) {
    try {
      read_parameters(write(text), o);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  static std::string replace(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  }
};

TEST_F(ParameterFileTest, ReadsSwiftHydroTestFile) {
  const RunParameters p = read_parameters(write(swift_sod));
  EXPECT_EQ(p.meta_data.run_name, "Sod shock 3D");
  EXPECT_EQ(p.time_integration.time_end, 0.2);
  EXPECT_EQ(p.time_integration.dt_min, 1e-7);
  EXPECT_EQ(p.snapshots.basename, "sodShock");
  EXPECT_EQ(p.snapshots.compression, 1);
  EXPECT_EQ(p.sph.resolution_eta, 1.2348);
  EXPECT_EQ(p.sph.CFL_condition, 0.1);
  EXPECT_EQ(p.sph.kernel, KernelChoice::cubic_spline);
  EXPECT_EQ(p.initial_conditions.file_name, "./sodShock.hdf5");
  EXPECT_TRUE(p.initial_conditions.periodic);
  EXPECT_EQ(p.physics.hydro, HydroChoice::sph);
  EXPECT_FALSE(p.physics.self_gravity);
  EXPECT_EQ(p.scheduler.cell_split_size, 400);          // default
  EXPECT_EQ(p.time_integration.time_step_limiter_ratio, 4);          // default
  EXPECT_EQ(p.time_integration.time_step_limiter_wake_up_ratio, 2);  // default
  EXPECT_DOUBLE_EQ(p.eos.gamma, 5.0 / 3.0);             // default
  const RunParameters swift_limiter = read_parameters(write(replace(
      swift_sod, "time_end:   0.2", "time_end: 0.2\n  time_step_limiter_wake_up_ratio: 4")));
  EXPECT_EQ(swift_limiter.time_integration.time_step_limiter_wake_up_ratio, 4);
  EXPECT_TRUE(p.time_integration.neighbour_consistent_kick);  // default
  const RunParameters plain_kick = read_parameters(write(replace(
      swift_sod, "time_end:   0.2", "time_end: 0.2\n  neighbour_consistent_kick: false")));
  EXPECT_FALSE(plain_kick.time_integration.neighbour_consistent_kick);
  EXPECT_EQ(p.statistics.energy_file_name, "statistics");
}

TEST_F(ParameterFileTest, RecordsDefaultsAndIgnoredKeys) {
  const RunParameters p = read_parameters(write(swift_sod));
  bool saw_default_eta_tolerance = false, saw_ignored = false, saw_given = false;
  for (const auto& u : p.used) {
    if (u.section == "SPH" && u.key == "h_tolerance") saw_default_eta_tolerance = u.is_default;
    if (u.section == "Scheduler" && u.key == "tasks_per_cell") saw_ignored = u.ignored;
    if (u.section == "SPH" && u.key == "CFL_condition") saw_given = !u.is_default;
  }
  EXPECT_TRUE(saw_default_eta_tolerance);
  EXPECT_TRUE(saw_ignored);
  EXPECT_TRUE(saw_given);
}

TEST_F(ParameterFileTest, UsedParametersFileReadsBack) {
  const RunParameters p = read_parameters(write(swift_sod));
  write_used_parameters(p, dir / "used_parameters.yml");
  std::ifstream in(dir / "used_parameters.yml");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("h_tolerance: 1e-04  # default"), std::string::npos) << text;
  EXPECT_NE(text.find("run_name: Sod shock 3D"), std::string::npos) << text;
  // The written file is itself a valid parameter file giving the same values.
  const RunParameters again = read_parameters(dir / "used_parameters.yml");
  EXPECT_EQ(again.sph.h_tolerance, p.sph.h_tolerance);
  EXPECT_EQ(again.time_integration.dt_max, p.time_integration.dt_max);
  EXPECT_EQ(again.meta_data.run_name, p.meta_data.run_name);
  EXPECT_EQ(again.used.size(), p.used.size());
}

TEST_F(ParameterFileTest, OverridesFromCommandLine) {
  const RunParameters p = read_parameters(
      write(swift_sod), {parse_override("SPH:CFL_condition:0.2"),
                         parse_override("Physics:hydro:none"),
                         parse_override("Snapshots:basename:other")});
  EXPECT_EQ(p.sph.CFL_condition, 0.2);
  EXPECT_EQ(p.physics.hydro, HydroChoice::none);
  EXPECT_EQ(p.snapshots.basename, "other");
  EXPECT_THROW(parse_override("SPH:CFL_condition"), InputError);
  const std::string e = error_of(swift_sod, {parse_override("SPH:CFL_conditon:0.2")});
  EXPECT_NE(e.find("(set with -P on the command line)"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'SPH:CFL_condition'"), std::string::npos) << e;
}

TEST_F(ParameterFileTest, UnknownKeySuggestsTheClosest) {
  const std::string e = error_of(replace(swift_sod, "resolution_eta:", "resolution_etaa:"));
  EXPECT_NE(e.find("params.yml"), std::string::npos) << e;
  EXPECT_NE(e.find("SPH:resolution_etaa"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'SPH:resolution_eta'"), std::string::npos) << e;
}

TEST_F(ParameterFileTest, UnknownSectionSuggestsTheClosest) {
  const std::string e = error_of(replace(swift_sod, "Statistics:", "Statistic:"));
  EXPECT_NE(e.find("Statistic: unknown section; did you mean 'Statistics'"), std::string::npos)
      << e;
}

TEST_F(ParameterFileTest, WrongTypeNamesTheExpectedForm) {
  std::string e = error_of(replace(swift_sod, "CFL_condition:         0.1", "CFL_condition: fast"));
  EXPECT_NE(e.find("SPH:CFL_condition: expected a finite real number, got 'fast'"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("line "), std::string::npos) << e;
  e = error_of(replace(swift_sod, "periodic:   1", "periodic:   maybe"));
  EXPECT_NE(e.find("InitialConditions:periodic: expected true/false or 1/0, got 'maybe'"),
            std::string::npos)
      << e;
  e = error_of(replace(swift_sod, "compression:         1", "compression: 1.5"));
  EXPECT_NE(e.find("Snapshots:compression: expected an integer"), std::string::npos) << e;
  e = error_of(replace(swift_sod, "dt_max:     1e-2", "dt_max: [1, 2]"));
  EXPECT_NE(e.find("got a list of 2 entries"), std::string::npos) << e;
}

TEST_F(ParameterFileTest, OutOfRangeValues) {
  std::string e = error_of(replace(swift_sod, "CFL_condition:         0.1", "CFL_condition: -1"));
  EXPECT_NE(e.find("SPH:CFL_condition: value -1 is out of range: must be in (0, 1]"),
            std::string::npos)
      << e;
  e = error_of(replace(swift_sod, "compression:         1", "compression: 12"));
  EXPECT_NE(e.find("Snapshots:compression: value 12 is out of range: must be in [0, 9]"),
            std::string::npos)
      << e;
  e = error_of(
      replace(swift_sod, "time_end:   0.2", "time_end: 0.2\n  time_step_limiter_ratio: 6"));
  EXPECT_NE(e.find("TimeIntegration:time_step_limiter_ratio (6) must be a power of two"),
            std::string::npos)
      << e;
  e = error_of(
      replace(swift_sod, "time_end:   0.2", "time_end: 0.2\n  time_step_limiter_ratio: 1"));
  EXPECT_NE(e.find("TimeIntegration:time_step_limiter_ratio: value 1 is out of range"),
            std::string::npos)
      << e;
  e = error_of(replace(swift_sod, "time_end:   0.2",
                       "time_end: 0.2\n  time_step_limiter_wake_up_ratio: 3"));
  EXPECT_NE(e.find("TimeIntegration:time_step_limiter_wake_up_ratio (3) must be a power of two"),
            std::string::npos)
      << e;
  // Waking later than the limiter's ratio would let neighbours' bins drift apart.
  e = error_of(replace(swift_sod, "time_end:   0.2",
                       "time_end: 0.2\n  time_step_limiter_ratio: 2\n"
                       "  time_step_limiter_wake_up_ratio: 4"));
  EXPECT_NE(e.find("TimeIntegration:time_step_limiter_wake_up_ratio (4) is larger than "
                   "time_step_limiter_ratio (2)"),
            std::string::npos)
      << e;
  e = error_of(replace(swift_sod, "time_end:   0.2", "time_end: -0.2"));
  EXPECT_NE(e.find("time_end (-0.2) is before time_begin (0)"), std::string::npos) << e;
}

TEST_F(ParameterFileTest, MissingRequiredKey) {
  const std::string e = error_of(replace(swift_sod, "  time_end:   0.2", ""));
  EXPECT_NE(e.find("TimeIntegration:time_end: missing required key (expected a real number)"),
            std::string::npos)
      << e;
}

TEST_F(ParameterFileTest, RequiredOnlyWhenModuleEnabled) {
  // Without hydro, SPH:CFL_condition may be left out; with it, it is required.
  const std::string without = replace(swift_sod, "  CFL_condition:         0.1", "");
  EXPECT_NE(error_of(without).find("SPH:CFL_condition: missing required key"),
            std::string::npos);
  EXPECT_EQ(error_of(replace(without, "hydro: sph", "hydro: none")), "");
  // Self-gravity needs the softenings.
  const std::string e = error_of(replace(swift_sod, "hydro: sph", "hydro: sph\n  self_gravity: true"));
  EXPECT_NE(e.find("Gravity:eta: missing required key"), std::string::npos) << e;
}

TEST_F(ParameterFileTest, BadChoiceListsTheOptions) {
  const std::string e =
      error_of(replace(swift_sod, "resolution_eta:", "kernel: cubic_splin\n  resolution_eta:"));
  EXPECT_NE(e.find("SPH:kernel: 'cubic_splin' is not one of cubic_spline | quintic_spline"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("did you mean 'cubic_spline'"), std::string::npos) << e;
}

// SPH:scheme: sphenix by default, with SPHENIX's viscosity defaults (alpha 0.1, beta 3) and
// switches read; classic keeps Monaghan's alpha 1, beta 2 and lists the switches as ignored.
TEST_F(ParameterFileTest, SchemeChoosesItsDefaultsAndKeys) {
  RunParameters p = read_parameters(write(swift_sod));
  EXPECT_EQ(p.sph.scheme, SphScheme::sphenix);
  EXPECT_EQ(p.sph.viscosity_alpha, 0.1);
  EXPECT_EQ(p.sph.viscosity_beta, 3.0);
  EXPECT_EQ(p.sph.viscosity_alpha_max, 2.0);
  EXPECT_EQ(p.sph.viscosity_length, 0.05);
  EXPECT_EQ(p.sph.diffusion_beta, 1.0);
  p = read_parameters(write(swift_sod), {parse_override("SPH:diffusion_alpha_max:0.5")});
  EXPECT_EQ(p.sph.diffusion_alpha_max, 0.5);
  p = read_parameters(write(swift_sod), {parse_override("SPH:scheme:classic"),
                                         parse_override("SPH:viscosity_length:0.3")});
  EXPECT_EQ(p.sph.scheme, SphScheme::classic);
  EXPECT_EQ(p.sph.viscosity_alpha, 1.0);
  EXPECT_EQ(p.sph.viscosity_beta, 2.0);
  bool listed_ignored = false;
  for (const auto& u : p.used)
    if (u.section == "SPH" && u.key == "viscosity_length") listed_ignored = u.ignored;
  EXPECT_TRUE(listed_ignored);
  std::string e = error_of(swift_sod, {parse_override("SPH:scheme:sphenx")});
  EXPECT_NE(e.find("'sphenx' is not one of sphenix | classic; did you mean 'sphenix'?"),
            std::string::npos)
      << e;
  e = error_of(swift_sod, {parse_override("SPH:viscosity_alpha_min:3")});
  EXPECT_NE(e.find("SPH:viscosity_alpha_min must not exceed viscosity_alpha_max"),
            std::string::npos)
      << e;
}

TEST_F(ParameterFileTest, NotYaml) {
  std::string e = error_of("SPH:\n  resolution_eta: [1.2\n  CFL: 3\n");
  EXPECT_NE(e.find("params.yml: not valid YAML"), std::string::npos) << e;
  EXPECT_NE(e.find("line"), std::string::npos) << e;
  e = error_of("just some words\n");
  EXPECT_NE(e.find("not a Kestrel parameter file"), std::string::npos) << e;
  e = error_of(replace(swift_sod, "SPH:\n  resolution_eta:        1.2348   # Target smoothing length in units of the mean inter-particle separation\n  CFL_condition:         0.1      # Courant-Friedrich-Levy condition for time integration.\n", "SPH: 3\n"));
  EXPECT_NE(e.find("params.yml: SPH: a section must be a mapping"), std::string::npos) << e;
}

TEST_F(ParameterFileTest, MissingFile) {
  try {
    read_parameters(dir / "nope.yml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.yml: parameter file not found"),
              std::string::npos);
  }
}

TEST_F(ParameterFileTest, OutputList) {
  write("# Time\n0.05\n0.1 # comment\n0.15\n", "output_list.txt");
  std::string text = replace(swift_sod, "delta_time:          0.2",
                             "output_list_on: 1\n  output_list: " +
                                 (dir / "output_list.txt").string());
  const RunParameters p = read_parameters(write(text));
  ASSERT_EQ(p.snapshots.output_times.size(), 3u);
  EXPECT_EQ(p.snapshots.output_times[1], 0.1);
  write("0.1\nabc\n", "output_list.txt");
  EXPECT_NE(error_of(text).find("output_list.txt: line 2: expected an output time, got 'abc'"),
            std::string::npos);
}

}  // namespace
