"""The equilibrium-sphere scenes (PlummerSphere_3D, HernquistSphere_3D): ICs and the shared
analysis.

A collisionless sphere (PartType1; G = M = a = 1) sampled from its isotropic distribution
function (gravity.sample_plummer / gravity.sample_hernquist), truncated at a radius, centred in
an open box, run for 10 dynamical times t_dyn = sqrt(r_h^3 / (G M / 2)) (r_h: half-mass radius
of the untruncated model; 1 / t_dyn is the circular angular frequency at r_h).  In equilibrium
nothing should change: the analysis measures the drift of the 10, 50 and 90 % Lagrangian radii
over all snapshots, the binned density profile against the model's, the total-energy change and
the virial ratio from statistics.txt, and (when the snapshots hold Potentials and
Accelerations) the potential and acceleration of every particle against the model's.
"""

import math
import os
import re

import numpy as np

from . import cli, gravity, norms
from . import snapshot as snap

FRACTIONS = (0.1, 0.5, 0.9)
DENSITY_BINS = 20            # logarithmic radial bins between the 1 % and 99 % mass radii
DENSITY_MIN_COUNT = 100      # bins with fewer particles are left out of the density error


class Model:
    def __init__(self, name, potential, truncation, box, description, centre_method):
        self.name = name
        self.centre_method = centre_method  # default centre of the analysis: com or density
        self.potential = potential        # the untruncated model (a gravity.Potential)
        self.truncation = truncation      # mass fraction (Plummer) or radius (Hernquist)
        self.box = box
        self.description = description

    @property
    def half_mass_radius(self):
        return float(self.potential.radius_of_mass_fraction(0.5))

    @property
    def dynamical_time(self):
        """t_dyn = sqrt(r_h^3 / (G M / 2)) of the untruncated model."""
        p = self.potential
        return math.sqrt(self.half_mass_radius ** 3 / (0.5 * p.G * p.M))

    def truncation_radius(self):
        if self.name == "plummer":
            return float(self.potential.radius_of_mass_fraction(self.truncation))
        return float(self.truncation)

    def truncated_mass_fraction(self):
        return float(self.potential.mass(self.truncation_radius())) / self.potential.M

    def sample(self, n, seed):
        p = self.potential
        if self.name == "plummer":
            return gravity.sample_plummer(n, p.M, p.a, p.G, self.truncation, seed)
        return gravity.sample_hernquist(n, p.M, p.a, p.G, self.truncation, seed)

    def exact_lagrangian_radii(self, total_mass, fractions=FRACTIONS):
        """Radii enclosing the fractions of the particles' total mass (the truncated model's
        mass M(<r_t))."""
        x = np.asarray(fractions) * total_mass / self.potential.M
        return self.potential.radius_of_mass_fraction(x)


def model(name, mass=1.0, scale=1.0, G=1.0):
    if name == "plummer":
        return Model(name, gravity.Plummer(mass, scale, G), 0.999, 200.0,
                     "Plummer sphere truncated at the radius of 99.9 % of M (38.7 a)", "com")
    if name == "hernquist":
        # The centre of mass of a sample reaching out to 100 a lies ~ 8 a / sqrt(N) from the
        # cusp (0.03 a for N = 1e5, 0.15 a for 3000), so the Lagrangian radii are measured about
        # the density centre by default.
        return Model(name, gravity.Hernquist(mass, scale, G), 100.0 * scale, 300.0,
                     "Hernquist sphere truncated at r = 100 a (98.0 % of M)", "density")
    raise ValueError(f"unknown model '{name}'")


# ---------------------------------------------------------------------------------------------
# Initial conditions


def make_ic(m, n, seed, box, output, t_end, virial_sample=2000, direct_sample=0):
    """Sample the model, centre it in the box, check that no particle can leave the box before
    t_end, write the ICs.  Returns a dict of the numbers printed."""
    pos, vel, mass = m.sample(n, seed)
    centre = np.full(3, 0.5 * box)
    r = np.sqrt(np.sum(pos * pos, axis=1))
    v = np.sqrt(np.sum(vel * vel, axis=1))
    energy = 0.5 * v * v + m.potential.potential(r)
    # An upper bound on the largest radius each particle can reach before t_end: its radial
    # apocentre (Phi(r_apo) = E; the truncated model's potential is deeper, so this is an upper
    # bound there too) and r + |v| t_end (outside r the speed only decreases).
    with np.errstate(divide="ignore", invalid="ignore"):
        r_apo = np.where(energy < 0, _radius_of_potential(m.potential, energy), np.inf)
    reach = float(np.max(np.minimum(r_apo, r + v * t_end)))
    if reach >= 0.5 * box:
        raise SystemExit(f"a particle could reach r = {reach:.4g} before t = {t_end}, outside "
                         f"the box (half-size {0.5 * box}); use a larger --box")
    ratio, k, w = gravity.virial_ratio_direct(pos, vel, mass, m.potential.G, virial_sample)
    # all particles: K, and W = 1/2 sum m Phi_model(r) in the truncated model's potential
    k_all = gravity.kinetic_energy(vel, mass)
    w_model = 0.5 * float(np.sum(mass * gravity.truncated_potential(m.potential, r,
                                                                    m.truncation_radius())))
    gravity.write_collisionless_ic(output, pos + centre, vel, mass, [box] * 3)
    density_centre = gravity.shrinking_sphere_centre(pos, mass)
    radii = gravity.lagrangian_radii(pos, mass, density_centre if m.centre_method == "density"
                                     else np.zeros(3))
    exact = m.exact_lagrangian_radii(mass.sum())
    info = {"density_centre_offset": float(np.sqrt(np.sum(density_centre ** 2))),
            "n": n, "mass": float(mass.sum()), "r_t": m.truncation_radius(),
            "t_dyn": m.dynamical_time, "reach": reach, "virial_ratio": ratio, "K": k, "W": w,
            "K_all": k_all, "W_model": w_model, "virial_ratio_model": 2.0 * k_all / abs(w_model),
            "unbound": int(np.sum(energy >= 0)),
            **{f"r{int(100 * f)}": float(x) for f, x in zip(FRACTIONS, radii)},
            **{f"r{int(100 * f)}_exact": float(x) for f, x in zip(FRACTIONS, exact)}}
    if direct_sample:
        info.update(direct_field_errors(m, pos, mass, direct_sample, seed))
    return info


def _radius_of_potential(p, phi):
    """r with Phi(r) = phi (phi < 0) for the Plummer and Hernquist models."""
    x = -p.G * p.M / np.asarray(phi)
    if isinstance(p, gravity.Plummer):
        return np.sqrt(np.maximum(x * x - p.a ** 2, 0.0))
    return np.maximum(x - p.a, 0.0)


def direct_field_errors(m, pos, mass, n_targets=1000, seed=0, softening=0.01):
    """The potential and acceleration of n_targets random particles by direct summation over
    all particles (Plummer softening), against the truncated model's: the relative L1 norms an
    exact gravity solver gives on this particle set (the floor set by sampling noise)."""
    rng = np.random.default_rng(seed + 17)
    pick = rng.choice(pos.shape[0], min(n_targets, pos.shape[0]), replace=False)
    phi = np.zeros(pick.size)
    acc = np.zeros((pick.size, 3))
    G = m.potential.G
    for start in range(0, pick.size, 64):
        idx = pick[start:start + 64]
        d = pos[None, :, :] - pos[idx, None, :]
        r2 = np.sum(d * d, axis=2) + softening ** 2
        inv = 1.0 / np.sqrt(r2)
        inv[np.arange(idx.size), idx] = 0.0
        phi[start:start + idx.size] = -G * np.sum(mass[None, :] * inv, axis=1)
        acc[start:start + idx.size] = G * np.sum((mass[None, :] * inv ** 3)[:, :, None] * d,
                                                 axis=1)
    return field_errors(m, pos[pick], phi, acc, np.zeros(3), float(mass.sum()),
                        prefix="direct_")


def field_errors(m, pos, phi, acc, centre, total_mass, prefix=""):
    """Relative L1 norms of the particles' potentials and accelerations against the truncated
    model's (mean |phi - phi_exact| / mean |phi_exact|, the same with |a - a_exact| for the
    vectors)."""
    d = pos - centre
    r = np.sqrt(np.sum(d * d, axis=1))
    r_t = m.truncation_radius()
    phi_e = gravity.truncated_potential(m.potential, r, r_t)
    out = {}
    if phi is not None:
        out[prefix + "potential_rel_l1"] = norms.relative_l1(phi, phi_e)
    if acc is not None:
        a_e = m.potential.acceleration(d)
        outside = r > r_t
        if np.any(outside):
            a_e[outside] = -(m.potential.G * total_mass / r[outside] ** 3)[:, None] * d[outside]
        diff = np.sqrt(np.sum((acc[:, :3] - a_e) ** 2, axis=1))
        out[prefix + "acceleration_rel_l1"] = float(np.mean(diff) / np.mean(
            np.sqrt(np.sum(a_e * a_e, axis=1))))
    return out


def ic_main(name, doc, default_output, default_t_end):
    m = model(name)
    p = cli.ic_parser(doc, default_output)
    p.add_argument("--n", type=int, default=100000, help="number of particles (default 1e5; "
                   "the CI test uses 2000)")
    p.add_argument("--box", type=float, default=m.box,
                   help=f"side of the open box, the sphere at its centre (default {m.box:g})")
    p.add_argument("--t-end", type=float, default=default_t_end,
                   help="run length for the check that no particle can leave the box")
    p.add_argument("--virial-sample", type=int, default=2000,
                   help="particles for the direct-summation virial ratio (default 2000)")
    p.add_argument("--direct-check", type=int, default=0, metavar="N",
                   help="also compute the potential and acceleration of N particles by direct "
                        "summation over all and print their L1 errors against the model")
    args = p.parse_args()
    info = make_ic(m, args.n, args.seed, args.box, args.output, args.t_end, args.virial_sample,
                   args.direct_check)
    print(f"{args.output}: {m.description}; N = {info['n']}, total mass {info['mass']:.6f}, "
          f"box {args.box:g} (centre {0.5 * args.box:g})")
    print(f"  t_dyn = {info['t_dyn']:.4f}; largest radius reachable by t = {args.t_end:g}: "
          f"{info['reach']:.4g}; unbound particles: {info['unbound']}")
    print(f"  density centre (shrinking sphere) - centre of mass: "
          f"{info['density_centre_offset']:.4f}")
    about = "density centre" if m.centre_method == "density" else "centre of mass"
    print(f"  Lagrangian radii 10/50/90 % (about the {about}): " + ", ".join(
        f"{info[f'r{k}']:.4f} (model {info[f'r{k}_exact']:.4f})" for k in (10, 50, 90)))
    print(f"  2K/|W| = {info['virial_ratio']:.4f} (direct summation over "
          f"{min(args.virial_sample, args.n)} particles: K = {info['K']:.5f}, "
          f"W = {info['W']:.5f}); all particles in the model potential: "
          f"2K/|W| = {info['virial_ratio_model']:.4f} (K = {info['K_all']:.5f}, "
          f"W = {info['W_model']:.5f})")
    if args.direct_check:
        print(f"  direct summation over all particles for {args.direct_check} of them: "
              f"potential L1 {info['direct_potential_rel_l1']:.3e}, acceleration L1 "
              f"{info['direct_acceleration_rel_l1']:.3e} (relative, against the model)")
    return 0


# ---------------------------------------------------------------------------------------------
# Analysis


def snapshot_series(path):
    """The snapshots <basename>_NNNN.hdf5 next to `path` up to and including it, in order."""
    path = os.path.abspath(path)
    m = re.fullmatch(r"(.*)_(\d+)\.hdf5", os.path.basename(path))
    if not m:
        return [path]
    files = snap.snapshot_files(os.path.dirname(path), m.group(1))
    number = int(m.group(2))
    out = [f for f in files
           if int(re.fullmatch(r".*_(\d+)\.hdf5", os.path.basename(f)).group(1)) <= number]
    return out or [path]


def read_collisionless(path):
    s = snap.read_snapshot(path, part_type=1)
    if s.count == 0:
        s = snap.read_snapshot(path, part_type=4)
    if s.count == 0:
        raise SystemExit(f"{path}: no PartType1 (or PartType4) particles")
    s.require("coordinates", "masses")
    return s


def density_profile(pos, mass, centre, r_lo, r_hi, bins=DENSITY_BINS):
    d = pos - centre
    r = np.sqrt(np.sum(d * d, axis=1))
    edges = np.geomspace(r_lo, r_hi, bins + 1)
    m, _ = np.histogram(r, bins=edges, weights=np.broadcast_to(mass, r.shape))
    counts, _ = np.histogram(r, bins=edges)
    vol = 4.0 / 3.0 * math.pi * (edges[1:] ** 3 - edges[:-1] ** 3)
    return np.sqrt(edges[1:] * edges[:-1]), m / vol, counts


def analyse(m, files, statistics=None, centre_method=None):
    centre_method = centre_method or m.centre_method
    times, radii, centres, masses = [], [], [], []
    first = last = None
    fields = {}
    for i, path in enumerate(files):
        s = read_collisionless(path)
        c = (gravity.shrinking_sphere_centre(s.coordinates, s.masses)
             if centre_method == "density" else gravity.centre_of_mass(s.coordinates, s.masses))
        times.append(s.time)
        centres.append(c)
        masses.append(float(np.sum(s.masses)))
        radii.append(gravity.lagrangian_radii(s.coordinates, s.masses, c))
        has_phi = s.potentials is not None and np.any(s.potentials != 0)
        has_acc = s.accelerations is not None and np.any(s.accelerations != 0)
        if not fields and (has_phi or has_acc):
            fields = field_errors(m, s.coordinates, s.potentials if has_phi else None,
                                  s.accelerations if has_acc else None, c,
                                  float(np.sum(s.masses)))
            fields["fields_time"] = s.time
        if i == 0:
            first = (s, c)
        last = (s, c)
    times = np.array(times)
    radii = np.array(radii)
    drift = np.max(np.abs(radii / radii[0] - 1.0), axis=0)
    exact = m.exact_lagrangian_radii(masses[0])
    lo, hi = m.exact_lagrangian_radii(masses[0], (0.01, 0.99))

    def profile_error(s, c):
        rc, rho, counts = density_profile(s.coordinates, s.masses, c, lo, hi)
        ok = counts >= DENSITY_MIN_COUNT
        err = np.abs(rho / m.potential.density(rc) - 1.0)[ok]
        return (float(np.mean(err)) if err.size else float("nan")), rc, rho

    err0, rc, rho0 = profile_error(*first)
    err1, _, rho1 = profile_error(*last)
    t_dyn = m.dynamical_time
    result = {
        "n_particles": first[0].count,
        "n_snapshots": len(files),
        "centre_method": centre_method,
        "time": float(times[-1]),
        "t_dyn": t_dyn,
        "time_in_t_dyn": float(times[-1] / t_dyn),
        "lagrangian_max_drift": float(np.max(drift)),
        "density_rel_error_initial": err0,
        "density_rel_error_final": err1,
        "centre_drift": float(np.max(np.sqrt(np.sum((np.array(centres) - centres[0]) ** 2,
                                                     axis=1)))),
        "mass_change": (masses[-1] - masses[0]) / masses[0],
        "energy_change": None, "energy_max_change": None,
        "virial_ratio_initial": None, "virial_ratio_final": None,
        "potential_rel_l1": None, "acceleration_rel_l1": None,
    }
    for k, f in enumerate(FRACTIONS):
        key = f"r{int(round(100 * f))}"
        result[f"{key}_initial"] = float(radii[0, k])
        result[f"{key}_final"] = float(radii[-1, k])
        result[f"{key}_exact"] = float(exact[k])
        result[f"{key}_max_drift"] = float(drift[k])
        result[f"{key}_initial_error"] = float(radii[0, k] / exact[k] - 1.0)
    result.update(fields)
    stats = None
    if statistics and os.path.exists(statistics):
        stats = snap.read_statistics(statistics)
        e = stats["E_tot"]
        if e.size:
            de = (e - e[0]) / abs(e[0])
            result["energy_change"] = float(de[-1])
            result["energy_max_change"] = float(np.max(np.abs(de)))
            q = 2.0 * stats["E_kin"] / np.abs(stats["E_pot"])
            result["virial_ratio_initial"] = float(q[0])
            result["virial_ratio_final"] = float(q[-1])
    series = {"time": times, "radii": radii, "profile": (rc, rho0, rho1)}
    return result, series, stats


def plot(m, result, series, stats, png, label):
    from . import plotting
    fig, axes = plotting.figure(2, 2, 11, 8)
    t = series["time"] / m.dynamical_time
    ax = axes[0, 0]
    for k, f in enumerate(FRACTIONS):
        key = f"r{int(round(100 * f))}"
        r = series["radii"][:, k]
        ax.plot(t, r / r[0] - 1.0, "o-", ms=3, lw=1.0, color=f"C{k}",
                label=f"{int(100 * f)} %: r(0) = {r[0]:.4g} (model {result[f'{key}_exact']:.4g})"
                      f", drift {result[f'{key}_max_drift']:.2%}")
    ax.axhline(0.0, color="0.5", lw=0.5)
    ax.set_xlabel(r"$t / t_{dyn}$")
    ax.set_ylabel(r"Lagrangian radius: $r(t) / r(0) - 1$")
    ax.legend(fontsize=7)
    ax = axes[0, 1]
    if stats is not None and stats["Time"].size:
        e = stats["E_tot"]
        ax.plot(stats["Time"] / m.dynamical_time, (e - e[0]) / abs(e[0]), lw=1.2)
        ax.set_title(f"energy change {result['energy_change']:+.2e}", fontsize=9)
    else:
        ax.text(0.5, 0.5, "no statistics.txt", ha="center", transform=ax.transAxes)
    ax.set_xlabel(r"$t / t_{dyn}$")
    ax.set_ylabel(r"$(E_{tot} - E_{tot}(0)) / |E_{tot}(0)|$")
    ax = axes[1, 0]
    rc, rho0, rho1 = series["profile"]
    rr = np.geomspace(rc[0] / 3, rc[-1] * 3, 300)
    ax.loglog(rr, m.potential.density(rr), "k-", lw=1.0, label="model")
    ax.loglog(rc, rho0, "o", ms=3, label=f"t = 0 ({result['density_rel_error_initial']:.1%})")
    ax.loglog(rc, rho1, "s", ms=3, mfc="none",
              label=f"t = {result['time']:.3g} ({result['density_rel_error_final']:.1%})")
    ax.set_xlabel("r")
    ax.set_ylabel(r"$\rho$")
    ax.legend(fontsize=7)
    ax = axes[1, 1]
    if stats is not None and stats["Time"].size:
        ax.plot(stats["Time"] / m.dynamical_time, 2.0 * stats["E_kin"] / np.abs(stats["E_pot"]),
                lw=1.2)
        ax.axhline(1.0, color="0.5", ls=":")
    ax.set_xlabel(r"$t / t_{dyn}$")
    ax.set_ylabel(r"virial ratio $2 E_{kin} / |E_{pot}|$")
    plotting.save(fig, png, f"{label}: N = {result['n_particles']}, t = {result['time']:.4g} "
                            f"= {result['time_in_t_dyn']:.3g} t_dyn "
                            f"(t_dyn = {m.dynamical_time:.4f})")


def analysis_main(name, scene_dir, basename, label):
    m = model(name)
    parser = cli.analysis_parser(f"{label} in equilibrium: Lagrangian radii and energy",
                                 scene_dir, basename, basename)
    parser.add_argument("--statistics", default=None,
                        help="statistics file (default: statistics.txt next to the snapshot)")
    parser.add_argument("--centre", choices=["com", "density"], default=m.centre_method,
                        help="centre of the Lagrangian radii and profiles: centre of mass or "
                             "the shrinking-sphere density centre (Power et al. 2003) (default "
                             f"for this scene: {m.centre_method})")
    args = cli.resolve(parser.parse_args())
    if args.statistics is None:
        args.statistics = os.path.join(os.path.dirname(os.path.abspath(args.snapshot)),
                                       "statistics.txt")
    files = snapshot_series(args.snapshot)
    result, series, stats = analyse(m, files, args.statistics, args.centre)
    if not args.no_plot:
        plot(m, result, series, stats, args.png, label)
    norms.report(result, args.json)
    return 0
