// The parameter schema: every section and key Kestrel reads, with defaults and checks.
#include <bit>
#include <fstream>
#include <optional>
#include <sstream>
#include <utility>

#include "core/error.hpp"
#include "io/parameter_reader.hpp"

namespace kestrel {

namespace {

void read_units(ParameterReader::Section& s, UnitSystem& units, bool required) {
  double mass = units.mass_in_cgs(), length = units.length_in_cgs(),
         velocity = units.velocity_in_cgs(), current = units.current_in_cgs(),
         temperature = units.temperature_in_cgs();
  s.required_if(required, "UnitMass_in_cgs", mass, Range::positive());
  s.required_if(required, "UnitLength_in_cgs", length, Range::positive());
  s.required_if(required, "UnitVelocity_in_cgs", velocity, Range::positive());
  s.required_if(required, "UnitCurrent_in_cgs", current, Range::positive());
  s.required_if(required, "UnitTemp_in_cgs", temperature, Range::positive());
  units = UnitSystem(mass, length, velocity, current, temperature);
}

std::vector<double> read_output_list(const std::filesystem::path& list,
                                     const std::filesystem::path& params) {
  std::ifstream in(list);
  if (!in)
    throw InputError(params.string() + ": Snapshots:output_list: cannot open '" + list.string() +
                     "'");
  std::vector<double> times;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string word;
    if (!(words >> word)) continue;
    if (word == "Time" || word == "Redshift" || word == "Scale-factor") continue;  // header
    double t = 0;
    try {
      std::size_t used = 0;
      t = std::stod(word, &used);
      if (used != word.size()) throw std::invalid_argument(word);
    } catch (const std::exception&) {
      throw InputError(list.string() + ": line " + std::to_string(number) +
                       ": expected an output time, got '" + word + "'");
    }
    if (!times.empty() && t < times.back())
      throw InputError(list.string() + ": line " + std::to_string(number) +
                       ": output times must be in increasing order");
    times.push_back(t);
  }
  if (times.empty()) throw InputError(list.string() + ": the output list holds no time");
  return times;
}

// An external potential's section (PointMassPotential, ...): read into the run's parameters
// when Physics:external_potential chose it, and only checked (into a scratch copy) when it is
// present for another choice. `own_keys` reads the potential's own keys.
template <class OwnKeys>
void read_potential_section(ParameterReader& r, RunParameters& p, const char* name,
                            ExternalPotentialChoice choice, OwnKeys&& own_keys) {
  const bool on = p.physics.external_potential == choice;
  auto s = r.section(name);
  ExternalPotentialParameters unused;
  auto& e = on ? p.external_potential : unused;
  if (!on && !s.present() && !r.discovering()) return;
  s.required_if(on, "position", e.position);
  s.optional("useabspos", e.useabspos);
  s.optional("timestep_mult", e.timestep_mult, Range::positive());
  own_keys(s, on, e);
}

// Each section is read by its own entry, so that a failure in one still lets the others
// register their keys (for the unknown-key check) before the first error is reported.
using SectionReaderFunction = void (*)(ParameterReader&, RunParameters&);
struct SectionEntry {
  const char* name;
  SectionReaderFunction read;
};

const SectionEntry section_entries[] = {
    {"MetaData",
     [](ParameterReader& r, RunParameters& p) {
       auto s = r.section("MetaData");
       s.optional("run_name", p.meta_data.run_name);
     }},
    {"Physics",
     [](ParameterReader& r, RunParameters& p) {
       auto s = r.section("Physics");
       s.choice("hydro", p.physics.hydro, {{"sph", HydroChoice::sph}, {"none", HydroChoice::none}});
       s.optional("self_gravity", p.physics.self_gravity);
       s.choice("external_potential", p.physics.external_potential,
                {{"none", ExternalPotentialChoice::none},
                 {"point_mass", ExternalPotentialChoice::point_mass},
                 {"isothermal_sphere", ExternalPotentialChoice::isothermal_sphere},
                 {"hernquist", ExternalPotentialChoice::hernquist},
                 {"nfw", ExternalPotentialChoice::nfw}});
       s.optional("cosmology", p.physics.cosmology);
       s.choice("cooling", p.physics.cooling, {{"none", CoolingChoice::none}});
       s.choice("star_formation", p.physics.star_formation, {{"none", StarFormationChoice::none}});
     }},
    {"InternalUnitSystem",
     [](ParameterReader& r, RunParameters& p) {
       auto s = r.section("InternalUnitSystem");
       read_units(s, p.internal_units, true);
     }},
    {"PhysicalConstants",
     [](ParameterReader& r, RunParameters& p) {
       auto s = r.section("PhysicalConstants");
       s.optional("G", p.G_override, Range::non_negative());
       s.accepted_without_effect("mu_0");
     }},
    {"TimeIntegration",
     [](ParameterReader& r, RunParameters& p) {
       auto s = r.section("TimeIntegration");
       auto& t = p.time_integration;
       s.required("time_begin", t.time_begin);
       s.required("time_end", t.time_end);
       s.required("dt_min", t.dt_min, Range::positive());
       s.required("dt_max", t.dt_max, Range::positive());
       s.optional("time_step_limiter", t.time_step_limiter);
       s.optional("time_step_limiter_ratio", t.time_step_limiter_ratio,
                  Range::between(2, 1 << 20));
       s.optional("time_step_limiter_wake_up_ratio", t.time_step_limiter_wake_up_ratio,
                  Range::between(2, 1 << 20));
       s.optional("neighbour_consistent_kick", t.neighbour_consistent_kick);
       s.optional("global_time_step", t.global_time_step);
       for (const char* k : {"max_dt_RMS_factor", "dt_RMS_use_gas_only", "max_nr_rt_subcycles"})
         s.accepted_without_effect(k);
       if (t.time_end < t.time_begin)
         throw InputError(r.file().string() + ": TimeIntegration:time_end (" +
                          format_double(t.time_end) + ") is before time_begin (" +
                          format_double(t.time_begin) + ")");
       for (const auto& [key, ratio] : {std::pair{"time_step_limiter_ratio",
                                                  t.time_step_limiter_ratio},
                                        std::pair{"time_step_limiter_wake_up_ratio",
                                                  t.time_step_limiter_wake_up_ratio}})
         if (!std::has_single_bit(static_cast<unsigned>(ratio)))
           throw InputError(r.file().string() + ": TimeIntegration:" + key + " (" +
                            std::to_string(ratio) +
                            ") must be a power of two (2, 4, 8, ...): steps are power-of-two "
                            "bins");
       if (t.time_step_limiter_wake_up_ratio > t.time_step_limiter_ratio)
         throw InputError(r.file().string() +
                          ": TimeIntegration:time_step_limiter_wake_up_ratio (" +
                          std::to_string(t.time_step_limiter_wake_up_ratio) +
                          ") is larger than time_step_limiter_ratio (" +
                          std::to_string(t.time_step_limiter_ratio) +
                          "): neighbours' steps would differ by more than the limiter allows");
       if (t.dt_max < t.dt_min)
         throw InputError(r.file().string() + ": TimeIntegration:dt_max (" +
                          format_double(t.dt_max) + ") is smaller than dt_min (" +
                          format_double(t.dt_min) + ")");
     }},
    {"Snapshots",
     [](ParameterReader& r, RunParameters& p) {
       auto s = r.section("Snapshots");
       auto& o = p.snapshots;
       s.required("basename", o.basename);
       s.optional("subdir", o.subdir);
       s.optional("output_list_on", o.output_list_on);
       s.required_if(o.output_list_on, "output_list", o.output_list);
       s.optional("time_first", o.time_first);
       s.required_if(!o.output_list_on, "delta_time", o.delta_time, Range::non_negative());
       s.optional("compression", o.compression, Range::between(0, 9));
       o.units = p.internal_units;
       read_units(s, o.units, false);
       for (const char* k :
            {"int_time_label_on", "select_output_on", "select_output", "invoke_stf", "invoke_fof",
             "invoke_ps", "distributed", "lustre_OST_checks", "lustre_OST_free", "lustre_OST_test",
             "run_on_dump", "dump_command", "subsample", "subsample_fraction",
             "use_delta_from_edge", "delta_from_edge", "scale_factor_first",
             "recording_triggers_part", "recording_triggers_bpart"})
         s.accepted_without_effect(k);
       if (!o.output_list_on && !(o.delta_time > 0.0))
         throw InputError(r.file().string() +
                          ": Snapshots:delta_time: must be > 0 (or set output_list_on)");
       if (o.output_list_on) o.output_times = read_output_list(o.output_list, r.file());
     }},
    {"Statistics",
     [](ParameterReader& r, RunParameters& p) {
       auto s = r.section("Statistics");
       auto& st = p.statistics;
       s.required("delta_time", st.delta_time, Range::positive());
       st.time_first = p.time_integration.time_begin;
       s.optional("time_first", st.time_first);
       s.optional("energy_file_name", st.energy_file_name);
       s.optional("timestep_file_name", st.timestep_file_name);
       for (const char* k : {"scale_factor_first", "output_list_on", "output_list"})
         s.accepted_without_effect(k);
     }},
    {"SPH",
     [](ParameterReader& r, RunParameters& p) {
       const bool hydro = p.physics.hydro == HydroChoice::sph;
       auto s = r.section("SPH");
       auto& h = p.sph;
       // The scheme first: it sets the defaults of the viscosity keys.
       SphScheme scheme = SphScheme::sphenix;
       s.choice("scheme", scheme,
                {{"sphenix", SphScheme::sphenix}, {"classic", SphScheme::classic}});
       h.set_scheme(scheme);
       s.choice("kernel", h.kernel,
                {{"cubic_spline", KernelChoice::cubic_spline},
                 {"quintic_spline", KernelChoice::quintic_spline},
                 {"wendland_c2", KernelChoice::wendland_c2},
                 {"wendland_c4", KernelChoice::wendland_c4},
                 {"wendland_c6", KernelChoice::wendland_c6},
                 {"gaussian", KernelChoice::gaussian}});
       s.optional("resolution_eta", h.resolution_eta, Range::positive());
       s.required_if(hydro, "CFL_condition", h.CFL_condition, Range{0.0, 1.0, false, true});
       s.optional("h_max", h.h_max, Range::positive());
       s.optional("h_min_ratio", h.h_min_ratio, Range::non_negative());
       s.optional("h_tolerance", h.h_tolerance, Range{0.0, 0.1, false, true});
       s.optional("h_tolerance_linearised", h.h_tolerance_linearised, Range::between(0.0, 0.1));
       s.optional("max_ghost_iterations", h.max_ghost_iterations, Range::at_least(1));
       s.optional("max_volume_change", h.max_volume_change, Range{1.0, 1e30, false, true});
       s.optional("viscosity_alpha", h.viscosity_alpha, Range::non_negative());
       s.optional("viscosity_beta", h.viscosity_beta, Range::non_negative());
       s.optional("balsara_switch", h.balsara_switch);
       s.optional("xsph_epsilon", h.xsph_epsilon, Range::between(0.0, 1.0));
       s.optional("minimal_temperature", h.minimal_temperature, Range::non_negative());
       s.optional("initial_temperature", h.initial_temperature, Range::non_negative());
       s.optional("H_mass_fraction", h.H_mass_fraction, Range::between(0.0, 1.0));
       s.optional("H_ionization_temperature", h.H_ionization_temperature, Range::positive());
       if (h.scheme == SphScheme::sphenix) {
         s.optional("viscosity_alpha_min", h.viscosity_alpha_min, Range::non_negative());
         s.optional("viscosity_alpha_max", h.viscosity_alpha_max, Range::positive());
         s.optional("viscosity_length", h.viscosity_length, Range::non_negative());
         s.optional("diffusion_alpha", h.diffusion_alpha, Range::non_negative());
         s.optional("diffusion_beta", h.diffusion_beta, Range::non_negative());
         s.optional("diffusion_alpha_min", h.diffusion_alpha_min, Range::non_negative());
         s.optional("diffusion_alpha_max", h.diffusion_alpha_max, Range::non_negative());
         const std::string where = r.file().string() + ": SPH:";
         if (!(h.viscosity_alpha_min <= h.viscosity_alpha_max))
           throw InputError(where + "viscosity_alpha_min must not exceed viscosity_alpha_max");
         if (!(h.diffusion_alpha_min <= h.diffusion_alpha_max))
           throw InputError(where + "diffusion_alpha_min must not exceed diffusion_alpha_max");
       } else {
         // The classic scheme's alpha is fixed and it has no conduction.
         for (const char* k : {"viscosity_alpha_min", "viscosity_alpha_max", "viscosity_length",
                               "diffusion_alpha", "diffusion_beta", "diffusion_alpha_min",
                               "diffusion_alpha_max"})
           s.accepted_without_effect(k);
       }
       for (const char* k : {"particle_splitting", "particle_splitting_mass_threshold",
                             "generate_random_ids", "use_mass_weighted_num_ngb"})
         s.accepted_without_effect(k);
     }},
    {"EoS",
     [](ParameterReader& r, RunParameters& p) {
       auto s = r.section("EoS");
       auto& e = p.eos;
       s.choice("type", e.type,
                {{"ideal_gas", EquationOfStateChoice::ideal_gas},
                 {"isothermal", EquationOfStateChoice::isothermal}});
       s.optional("gamma", e.gamma, Range{1.0, 10.0, false, true});
       s.required_if(e.type == EquationOfStateChoice::isothermal, "isothermal_internal_energy",
                     e.isothermal_internal_energy, Range::non_negative());
       if (e.type == EquationOfStateChoice::isothermal && !(e.isothermal_internal_energy > 0.0))
         throw InputError(r.file().string() +
                          ": EoS:isothermal_internal_energy: must be > 0 for an isothermal gas");
     }},
    {"Gravity",
     [](ParameterReader& r, RunParameters& p) {
       const bool gravity = p.physics.self_gravity;
       auto s = r.section("Gravity");
       auto& g = p.gravity;
       s.required_if(gravity, "eta", g.eta, Range::positive());
       s.choice("MAC", g.MAC,
                {{"adaptive", MultipoleAcceptance::adaptive},
                 {"geometric", MultipoleAcceptance::geometric}});
       s.optional("theta_cr", g.theta_cr, Range{0.0, 1.0, false, false});
       s.optional("epsilon_fmm", g.epsilon_fmm, Range::positive());
       s.optional("multipole_order", g.multipole_order, Range::between(1, 6));
       s.optional("direct", g.direct);
       s.optional("comoving_DM_softening", g.comoving_DM_softening, Range::non_negative());
       s.required_if(gravity, "max_physical_DM_softening", g.max_physical_DM_softening,
                     Range::non_negative());
       s.optional("comoving_baryon_softening", g.comoving_baryon_softening, Range::non_negative());
       s.required_if(gravity, "max_physical_baryon_softening", g.max_physical_baryon_softening,
                     Range::non_negative());
       s.optional("mesh_side_length", g.mesh_side_length, Range::non_negative());
       s.optional("a_smooth", g.a_smooth, Range::positive());
       s.optional("r_cut_max", g.r_cut_max, Range::positive());
       s.optional("r_cut_min", g.r_cut_min, Range::non_negative());
       s.optional("rebuild_frequency", g.rebuild_frequency, Range::between(0.0, 1.0));
       for (const char* k :
            {"use_tree_below_softening", "allow_truncation_in_MAC", "rebuild_active_fraction",
             "distributed_mesh", "dithering", "dithering_ratio", "mesh_uses_local_patches",
             "softening_ratio_background", "max_adaptive_softening", "min_adaptive_softening",
             "use_fast_mesh_assignment"})
         s.accepted_without_effect(k);
     }},
    {"PointMassPotential",
     [](ParameterReader& r, RunParameters& p) {
       read_potential_section(r, p, "PointMassPotential", ExternalPotentialChoice::point_mass,
                              [](auto& s, bool on, ExternalPotentialParameters& e) {
                                s.required_if(on, "mass", e.mass, Range::positive());
                              });
     }},
    {"IsothermalPotential",
     [](ParameterReader& r, RunParameters& p) {
       read_potential_section(r, p, "IsothermalPotential",
                              ExternalPotentialChoice::isothermal_sphere,
                              [](auto& s, bool on, ExternalPotentialParameters& e) {
                                s.required_if(on, "vrot", e.vrot, Range::positive());
                                s.optional("epsilon", e.epsilon, Range::non_negative());
                              });
     }},
    {"HernquistPotential",
     [](ParameterReader& r, RunParameters& p) {
       read_potential_section(
           r, p, "HernquistPotential", ExternalPotentialChoice::hernquist,
           [&r](auto& s, bool on, ExternalPotentialParameters& e) {
             s.required_if(on, "mass", e.mass, Range::positive());
             s.required_if(on, "scalelength", e.scalelength, Range::positive());
             s.optional("epsilon", e.epsilon, Range::non_negative());
             bool idealized_disk = false;
             s.optional("idealizeddisk", idealized_disk);
             if (idealized_disk)
               throw InputError(r.file().string() +
                                ": HernquistPotential:idealizeddisk: the M200/concentration "
                                "form is not available in Kestrel; give mass and scalelength");
           });
     }},
    {"NFWPotential",
     [](ParameterReader& r, RunParameters& p) {
       read_potential_section(r, p, "NFWPotential", ExternalPotentialChoice::nfw,
                              [](auto& s, bool on, ExternalPotentialParameters& e) {
                                s.required_if(on, "M_200", e.M_200, Range::positive());
                                s.required_if(on, "concentration", e.concentration,
                                              Range::positive());
                                s.required_if(on, "critical_density", e.critical_density,
                                              Range::positive());
                                s.optional("epsilon", e.epsilon, Range::non_negative());
                              });
     }},
    {"Cosmology",
     [](ParameterReader& r, RunParameters& p) {
       const bool cosmo = p.physics.cosmology;
       auto s = r.section("Cosmology");
       auto& c = p.cosmology;
       s.required_if(cosmo, "h", c.h, Range::positive());
       s.required_if(cosmo, "a_begin", c.a_begin, Range{0.0, 1.0, false, true});
       s.required_if(cosmo, "a_end", c.a_end, Range::positive());
       s.required_if(cosmo, "Omega_cdm", c.Omega_cdm, Range::non_negative());
       s.required_if(cosmo, "Omega_lambda", c.Omega_lambda);
       s.required_if(cosmo, "Omega_b", c.Omega_b, Range::non_negative());
       s.optional("Omega_r", c.Omega_r, Range::non_negative());
       s.optional("w_0", c.w_0);
       s.optional("w_a", c.w_a);
       s.optional("T_nu_0", c.T_nu_0, Range::non_negative());
       s.optional("N_ur", c.N_ur, Range::non_negative());
       s.optional("N_nu", c.N_nu, Range::non_negative());
       for (const char* k : {"M_nu_eV", "deg_nu", "Omega_nu_0", "Omega_k"})
         s.accepted_without_effect(k);
     }},
    {"InitialConditions",
     [](ParameterReader& r, RunParameters& p) {
       auto s = r.section("InitialConditions");
       auto& ic = p.initial_conditions;
       s.required("file_name", ic.file_name);
       s.required("periodic", ic.periodic);
       s.optional("cleanup_h_factors", ic.cleanup_h_factors);
       s.optional("cleanup_velocity_factors", ic.cleanup_velocity_factors);
       s.optional("cleanup_smoothing_lengths", ic.cleanup_smoothing_lengths);
       s.optional("replicate", ic.replicate, Range::at_least(1));
       s.optional("shift", ic.shift);
       s.optional("smoothing_length_scaling", ic.smoothing_length_scaling, Range::positive());
       s.optional("remap_ids", ic.remap_ids);
       for (const char* k : {"generate_gas_in_ics", "metadata_group_name", "stars_smoothing_length",
                             "black_holes_smoothing_length"})
         s.accepted_without_effect(k);
     }},
    {"Scheduler",
     [](ParameterReader& r, RunParameters& p) {
       auto s = r.section("Scheduler");
       auto& sc = p.scheduler;
       s.optional("cell_split_size", sc.cell_split_size, Range::at_least(1));
       s.optional("max_top_level_cells", sc.max_top_level_cells, Range::between(1, 1024));
       s.optional("leaf_size", sc.leaf_size, Range::between(1, 4096));
       s.optional("gravity_leaf_size", sc.gravity_leaf_size, Range::between(1, 4096));
       // SWIFT's scheduler tuning knobs; Kestrel sizes its task graph itself.
       for (const char* k : {"tasks_per_cell",
                             "links_per_tasks",
                             "nr_queues",
                             "cell_max_size",
                             "cell_sub_size_pair_hydro",
                             "cell_sub_size_self_hydro",
                             "cell_sub_size_pair_grav",
                             "cell_sub_size_self_grav",
                             "cell_sub_size_pair_stars",
                             "cell_sub_size_self_stars",
                             "cell_recurse_size_pair_hydro",
                             "cell_recurse_size_self_hydro",
                             "cell_subdepth_diff_grav",
                             "cell_extra_parts",
                             "cell_extra_gparts",
                             "cell_extra_sparts",
                             "cell_extra_bparts",
                             "cell_extra_sinks",
                             "engine_max_parts_per_ghost",
                             "engine_max_sparts_per_ghost",
                             "engine_max_parts_per_cooling",
                             "engine_foreign_alloc_margin",
                             "engine_redist_alloc_margin",
                             "mpi_message_limit",
                             "dependency_graph_frequency",
                             "dependency_graph_cell",
                             "task_level_output_frequency",
                             "grid_split_threshold",
                             "free_foreign_during_rebuild",
                             "free_foreign_during_restart"})
         s.accepted_without_effect(k);
     }},
    {"Restarts",
     [](ParameterReader& r, RunParameters& p) {
       auto s = r.section("Restarts");
       auto& rs = p.restarts;
       s.optional("enable", rs.enable);
       s.optional("subdir", rs.subdir);
       s.optional("basename", rs.basename);
       s.optional("delta_hours", rs.delta_hours, Range::positive());
       s.optional("stop_steps", rs.stop_steps, Range::at_least(1));
       s.optional("max_run_time", rs.max_run_time, Range::positive());
       for (const char* k : {"save", "onexit", "resubmit_on_exit", "resubmit_command", "lose_work",
                             "lustre_OST_checks", "lustre_OST_free", "lustre_OST_test"})
         s.accepted_without_effect(k);
     }},
};

void read_all_sections(ParameterReader& r, RunParameters& p) {
  // First every section registers its keys, so that an unknown (often misspelt) key is
  // reported before the missing or invalid value it usually explains.
  r.set_discovering(true);
  for (const SectionEntry& e : section_entries) {
    RunParameters scratch;
    try {
      e.read(r, scratch);
    } catch (const InputError&) {
      // checks on default values; the real pass below reports what matters
    }
  }
  r.set_discovering(false);
  r.reject_unknown_keys();
  for (const SectionEntry& e : section_entries) e.read(r, p);
}

}  // namespace

ParameterOverride parse_override(const std::string& text) {
  const auto first = text.find(':');
  const auto second = first == std::string::npos ? first : text.find(':', first + 1);
  if (first == std::string::npos || second == std::string::npos || first == 0 ||
      second == first + 1)
    throw InputError("-P " + text + ": expected the form Section:key:value");
  return {text.substr(0, first), text.substr(first + 1, second - first - 1),
          text.substr(second + 1)};
}

RunParameters read_parameters(const std::filesystem::path& file,
                              const std::vector<ParameterOverride>& overrides) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    throw InputError(file.string() + ": parameter file not found");
  if (std::filesystem::is_directory(file, ec))
    throw InputError(file.string() + ": is a directory, not a parameter file");
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open the parameter file");
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    throw InputError(file.string() + ": not valid YAML: " + e.msg + " (line " +
                     std::to_string(e.mark.line + 1) + ", column " +
                     std::to_string(e.mark.column + 1) + ")");
  }
  if (!root.IsMap())
    throw InputError(file.string() +
                     ": not a Kestrel parameter file: expected YAML sections "
                     "('Section:' lines holding 'key: value' lines)");

  std::vector<std::string> override_keys;
  for (const auto& o : overrides) {
    YAML::Node section = root[o.section];
    if (section.IsDefined() && !section.IsNull() && !section.IsMap())
      throw InputError("-P " + o.section + ":" + o.key + ": section is not a mapping");
    try {
      root[o.section][o.key] = YAML::Load(o.value);
    } catch (const YAML::Exception& e) {
      throw InputError("-P " + o.section + ":" + o.key + ":" + o.value +
                       ": value is not valid YAML: " + e.msg);
    }
    override_keys.push_back(o.section + ":" + o.key);
  }

  RunParameters p;
  p.file = file;
  ParameterReader reader(file, root, override_keys);
  read_all_sections(reader, p);
  p.used = reader.take_used();
  return p;
}

void write_used_parameters(const RunParameters& params, const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw InputError(file.string() + ": cannot write");
  out << "# Every parameter this Kestrel run used (read from " << params.file.string()
      << ").\n# '# default' marks values not given in the file; '# ignored' marks SWIFT keys "
         "accepted without effect.\n";
  std::string section;
  for (const auto& u : params.used) {
    if (u.section != section) {
      section = u.section;
      out << "\n" << section << ":\n";
    }
    std::string value = u.value;
    if (u.is_text) {  // quote strings that YAML would read as something else
      YAML::Emitter e;
      e << u.value;
      value = u.value.empty() ? "\"\"" : e.c_str();
    }
    out << "  " << u.key << ": " << value;
    if (u.is_default) out << "  # default";
    if (u.ignored) out << "  # ignored (SWIFT key without effect in Kestrel)";
    out << "\n";
  }
}

}  // namespace kestrel
