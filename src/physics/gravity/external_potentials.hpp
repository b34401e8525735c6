// Fixed background potentials (Physics:external_potential), each a small type with the field at
// an offset from its centre. Parameter names are SWIFT's (PointMassPotential,
// IsothermalPotential, HernquistPotential, NFWPotential). Every potential is spherical, so
// the field is  a = -(dPhi/dr) r_vec / r, and the time-step criterion is a fraction of the
// local dynamical time: dt = timestep_mult * sqrt(r / |a|) (a circular orbit at r takes
// 2 pi sqrt(r / |a|)).
#pragma once

#include <array>
#include <cmath>
#include <numbers>
#include <variant>

namespace kestrel::gravity {

struct ExternalField {
  double potential = 0;  // specific potential
  double ax = 0, ay = 0, az = 0;
};

// Phi = -G M / r.
struct PointMassPotential {
  double G_mass = 0;  // G M
  ExternalField at(double dx, double dy, double dz) const {
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double inv_r = 1.0 / std::sqrt(r2);
    const double f = G_mass * inv_r * inv_r * inv_r;
    return {-G_mass * inv_r, -f * dx, -f * dy, -f * dz};
  }
};

// Singular isothermal sphere, softened: Phi = v_rot^2 ln(sqrt(r^2 + eps^2)); flat rotation
// curve v_c = v_rot for r >> eps (Binney & Tremaine 2008, eq. 2.63 with the core of eps).
struct IsothermalPotential {
  double vrot2 = 0;
  double epsilon2 = 0;
  ExternalField at(double dx, double dy, double dz) const {
    const double re2 = dx * dx + dy * dy + dz * dz + epsilon2;
    const double f = vrot2 / re2;
    return {0.5 * vrot2 * std::log(re2), -f * dx, -f * dy, -f * dz};
  }
};

// Hernquist (1990, eq. 2) sphere of mass M and scale length a, softened:
// Phi = -G M / (r_e + a), r_e = sqrt(r^2 + eps^2).
struct HernquistPotential {
  double G_mass = 0;
  double scale_length = 0;
  double epsilon2 = 0;
  ExternalField at(double dx, double dy, double dz) const {
    const double re = std::sqrt(dx * dx + dy * dy + dz * dz + epsilon2);
    const double s = re + scale_length;
    const double f = G_mass / (s * s * re);  // (dPhi/dr_e) / r_e
    return {-G_mass / s, -f * dx, -f * dy, -f * dz};
  }
};

// Navarro, Frenk & White (1997) halo of mass M_200 within R_200 (mean density 200 rho_crit)
// and concentration c = R_200 / r_s: Phi = -G M_200 / f(c) ln(1 + r_e / r_s) / r_e, with
// f(c) = ln(1 + c) - c / (1 + c) and r_e = sqrt(r^2 + eps^2).
struct NFWPotential {
  double G_mass_over_fc = 0;  // G M_200 / f(c)
  double scale_radius = 0;
  double epsilon2 = 0;
  static NFWPotential from(double G, double M_200, double concentration,
                           double critical_density, double epsilon) {
    const double R_200 =
        std::cbrt(3.0 * M_200 / (4.0 * std::numbers::pi * 200.0 * critical_density));
    const double c = concentration;
    const double fc = std::log1p(c) - c / (1.0 + c);
    return {G * M_200 / fc, R_200 / c, epsilon * epsilon};
  }
  ExternalField at(double dx, double dy, double dz) const {
    const double re = std::sqrt(dx * dx + dy * dy + dz * dz + epsilon2);
    const double x = re / scale_radius;
    const double lg = std::log1p(x);
    // dPhi/dr_e = G M / f(c) [ln(1+x)/r_e^2 - 1/(r_e (r_s + r_e))]
    const double dphi = G_mass_over_fc * (lg / (re * re) - 1.0 / (re * (scale_radius + re)));
    const double f = dphi / re;
    return {-G_mass_over_fc * lg / re, -f * dx, -f * dy, -f * dz};
  }
};

struct NoExternalPotential {
  ExternalField at(double, double, double) const { return {}; }
};

using ExternalPotentialModel = std::variant<NoExternalPotential, PointMassPotential,
                                            IsothermalPotential, HernquistPotential,
                                            NFWPotential>;

// The potential with its centre and time-step factor.
struct ExternalPotential {
  ExternalPotentialModel model;
  std::array<double, 3> centre{0, 0, 0};
  double timestep_mult = 0.03;

  bool enabled() const { return !std::holds_alternative<NoExternalPotential>(model); }

  ExternalField at(double x, double y, double z) const {
    return std::visit(
        [&](const auto& p) { return p.at(x - centre[0], y - centre[1], z - centre[2]); },
        model);
  }
  // dt = timestep_mult sqrt(r / |a|) (infinite without a potential or with no field).
  double time_step(double x, double y, double z) const {
    if (!enabled()) return INFINITY;
    const ExternalField f = at(x, y, z);
    const double a = std::sqrt(f.ax * f.ax + f.ay * f.ay + f.az * f.az);
    const double dx = x - centre[0], dy = y - centre[1], dz = z - centre[2];
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (!(a > 0.0)) return INFINITY;
    return timestep_mult * std::sqrt(r / a);
  }
};

}  // namespace kestrel::gravity
