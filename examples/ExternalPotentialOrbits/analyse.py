#!/usr/bin/python3
"""Test-particle orbits in the external potentials: energy, angular momentum, radial period.

    analyse.py [TARGET] [--run-dir DIR] [--output-dir DIR] [--no-plot]

TARGET: a potential (point_mass, isothermal_sphere, hernquist, nfw), `all` (the default: every
potential whose snapshots are in --run-dir, default this folder) or a snapshot file (its series
<basename>_NNNN.hdf5 up to it is analysed; the potential comes from the snapshot's Parameters
group, else from the YAML file of that name next to it or in this folder).

The potentials (G = 1, r = |x - position|, r_e = sqrt(r^2 + epsilon^2)), as Kestrel implements
them (gravity.PointMass, IsothermalSphere, Hernquist, NFW in tools/kestrel_py/gravity.py):
  point_mass         Phi = -G M / r
  isothermal_sphere  Phi = vrot^2 ln(r_e)
  hernquist          Phi = -G M / (r_e + scalelength)
  nfw                Phi = -G M_200 / f(c) ln(1 + r_e / r_s) / r_e,  f(c) = ln(1 + c) - c / (1 + c),
                     r_s = R_200 / c, R_200 = (3 M_200 / (4 pi 200 critical_density))^(1/3)
Per particle (matched by ParticleIDs across the snapshots): E = v^2/2 + Phi(r) and
L = x (x) v against their values in the first snapshot; the pericentre times (the analytic
time from the pericentre to the nearest snapshot on that snapshot's own orbit, see
gravity.pericentres_from_samples) give the measured radial period (mean interval) and the
apsidal precession per period, against T_r = 2 int dr / sqrt(2 (E - Phi) - L^2/r^2) and
dphi = 2 int L dr / (r^2 sqrt(...)) (Binney & Tremaine 2008, eqs. 3.17, 3.18b) for the first
snapshot's E and L.

Prints ONE JSON line (also in orbits_<potential>_norms.json, or orbits_norms.json for `all`);
keys in README.md.  Figure orbits_<potential>.png (or one per potential for `all`).
"""

import argparse
import math
import os
import re
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools"))

from kestrel_py import gravity, norms, sphere_scene  # noqa: E402
from kestrel_py import snapshot as snap  # noqa: E402

POTENTIALS = ("point_mass", "isothermal_sphere", "hernquist", "nfw")


def parameters(snapshot_path, potential_hint=None):
    """The run's parameters as a dict of sections: from the snapshot's Parameters group when it
    names an external potential, else from <basename>.yml next to the snapshot or here."""
    import yaml
    flat = snap.snapshot_parameters(snapshot_path)
    if flat.get("Physics:external_potential", "none") not in ("", "none"):
        out = {}
        for key, value in flat.items():
            section, _, name = key.partition(":")
            try:
                value = yaml.safe_load(value)
            except yaml.YAMLError:
                pass
            out.setdefault(section, {})[name] = value
        return out
    base = potential_hint or re.sub(r"_\d+\.hdf5$", "", os.path.basename(snapshot_path))
    for folder in (os.path.dirname(os.path.abspath(snapshot_path)), HERE):
        path = os.path.join(folder, f"{base}.yml")
        if os.path.exists(path):
            with open(path) as f:
                return yaml.safe_load(f)
    raise SystemExit(f"{snapshot_path}: no Parameters group naming an external potential and no "
                     f"{base}.yml next to it or in {HERE}")


def read_series(files):
    """times (S,), ids (N,), positions and velocities (S, N, 3) (particles sorted by ID), and
    the Potentials / Accelerations datasets when every snapshot has them."""
    times, xs, vs, phis, accs = [], [], [], [], []
    ids = None
    box = None
    for path in files:
        s = snap.read_snapshot(path, part_type=1)
        s.require("coordinates", "velocities", "ids")
        order = np.argsort(s.ids)
        if ids is None:
            ids = s.ids[order]
            box = s.box_size
        elif not np.array_equal(ids, s.ids[order]):
            raise SystemExit(f"{path}: the particle IDs differ from the first snapshot's")
        times.append(s.time)
        xs.append(s.coordinates[order])
        vs.append(s.velocities[order])
        phis.append(None if s.potentials is None else s.potentials[order])
        accs.append(None if s.accelerations is None else s.accelerations[order])
    phi = np.array(phis) if all(p is not None for p in phis) else None
    acc = np.array(accs) if all(a is not None for a in accs) else None
    return np.array(times), ids, np.array(xs), np.array(vs), phi, acc, box


def analyse_series(files, potential_hint=None):
    params = parameters(files[-1], potential_hint)
    name = params["Physics"]["external_potential"]
    times, ids, x, v, phi_snap, acc_snap, box = read_series(files)
    pot = gravity.external_potential(name, params[gravity.EXTERNAL_POTENTIALS[name][0]],
                                     float(params.get("PhysicalConstants", {}).get("G", 1.0)),
                                     box)
    d = x - np.asarray(pot.centre)
    r = np.sqrt(np.sum(d * d, axis=2))
    E = 0.5 * np.sum(v * v, axis=2) + pot.potential(r)
    Lvec = np.cross(d, v)
    dE = (E - E[0]) / np.abs(E[0])
    dL = np.sqrt(np.sum((Lvec - Lvec[0]) ** 2, axis=2)) / np.sqrt(np.sum(Lvec[0] ** 2, axis=1))
    n = ids.size
    per = {"T_r_exact": [], "T_r_measured": [], "period_error": [], "precession_exact": [],
           "precession_measured": [], "precession_error": [], "pericentres": [], "r_p": [],
           "r_a": [], "pericentre_times": []}
    for k in range(n):
        L0 = float(np.sqrt(np.sum(Lvec[0, k] ** 2)))
        orbit = gravity.radial_period(pot, float(E[0, k]), L0)
        tp, dirs = gravity.pericentres_from_samples(pot, times, d[:, k], v[:, k])
        prec_exact = gravity.wrap_angle(orbit["dphi"] - 2.0 * math.pi)
        per["T_r_exact"].append(orbit["T_r"])
        per["r_p"].append(orbit["r_p"])
        per["r_a"].append(orbit["r_a"])
        per["precession_exact"].append(prec_exact)
        per["pericentres"].append(int(tp.size))
        per["pericentre_times"].append(tp)
        if tp.size >= 2:
            t_meas = (tp[-1] - tp[0]) / (tp.size - 1)
            prec = float(np.mean(gravity.apsidal_precession(dirs, Lvec[0, k])))
            per["T_r_measured"].append(t_meas)
            per["period_error"].append(t_meas / orbit["T_r"] - 1.0)
            per["precession_measured"].append(prec)
            per["precession_error"].append(gravity.wrap_angle(prec - prec_exact))
        else:
            for key in ("T_r_measured", "period_error", "precession_measured",
                        "precession_error"):
                per[key].append(float("nan"))
    worst = int(np.argmax(np.abs(dE[-1])))
    result = {
        "potential": name,
        "n_particles": n,
        "n_snapshots": len(files),
        "time": float(times[-1]),
        "energy_max_change": float(np.max(np.abs(dE))),
        "energy_change": float(dE[-1, worst]),
        "angular_momentum_max_change": float(np.max(dL)),
        "period_max_error": _max_abs(per["period_error"]),
        "precession_max_error": _max_abs(per["precession_error"]),
        "pericentres_min": int(min(per["pericentres"])),
        "potential_formula_error": None,
        "acceleration_formula_error": None,
    }
    for key in ("T_r_exact", "T_r_measured", "period_error", "precession_exact",
                "precession_measured", "r_p", "r_a"):
        result[key] = [float(q) for q in per[key]]
    if phi_snap is not None:
        exact = pot.potential(r)
        result["potential_formula_error"] = float(np.max(np.abs(phi_snap - exact)) /
                                                  np.max(np.abs(exact)))
    if acc_snap is not None:
        exact = pot.acceleration(d.reshape(-1, 3)).reshape(d.shape)
        diff = np.sqrt(np.sum((acc_snap[..., :3] - exact) ** 2, axis=2))
        result["acceleration_formula_error"] = float(np.max(diff / np.sqrt(
            np.sum(exact * exact, axis=2))))
    series = {"times": times, "r": r, "dE": dE, "dL": dL, "d": d, "L0": Lvec[0],
              "pericentre_times": per["pericentre_times"]}
    return result, series


def _max_abs(values):
    a = np.abs(np.asarray(values, dtype=np.float64))
    return float(np.max(a)) if a.size and np.all(np.isfinite(a)) else float("nan")


def plot(result, series, png):
    from kestrel_py import plotting
    fig, axes = plotting.figure(2, 2, 11, 8)
    t = series["times"]
    n = series["r"].shape[1]
    ax = axes[0, 0]
    for k in range(n):
        # the orbit in its own plane (basis: first position, L x first position)
        L0 = series["L0"][k] / np.linalg.norm(series["L0"][k])
        e1 = series["d"][0, k] / np.linalg.norm(series["d"][0, k])
        e2 = np.cross(L0, e1)
        ax.plot(series["d"][:, k] @ e1, series["d"][:, k] @ e2, ".-", ms=1.5, lw=0.5,
                label=f"particle {k + 1}: r_p = {result['r_p'][k]:.3g}")
    ax.plot([0], [0], "k+")
    ax.set_aspect("equal")
    ax.set_xlabel("x (orbital plane)")
    ax.set_ylabel("y (orbital plane)")
    ax.legend(fontsize=7)
    ax = axes[0, 1]
    for k in range(n):
        ax.plot(t, series["r"][:, k], lw=0.8)
        for tp in series["pericentre_times"][k]:
            ax.axvline(tp, color=f"C{k}", lw=0.3, alpha=0.5)
    ax.set_xlabel("time")
    ax.set_ylabel("r (vertical lines: pericentres)")
    ax = axes[1, 0]
    for k in range(n):
        ax.plot(t, series["dE"][:, k], lw=0.8, label=f"E, particle {k + 1}")
        ax.plot(t, series["dL"][:, k], "--", lw=0.8, color=f"C{k}")
    ax.set_xlabel("time")
    ax.set_ylabel(r"$\Delta E / |E_0|$ (solid), $|\Delta \vec L| / L_0$ (dashed)")
    ax.legend(fontsize=7)
    ax = axes[1, 1]
    for k in range(n):
        tp = series["pericentre_times"][k]
        if tp.size >= 2:
            ax.plot(0.5 * (tp[1:] + tp[:-1]), np.diff(tp) / result["T_r_exact"][k] - 1.0, "o-",
                    ms=3, lw=0.8, label=f"particle {k + 1}: T_r = {result['T_r_exact'][k]:.4f}")
    ax.axhline(0.0, color="0.5", lw=0.5)
    ax.set_xlabel("time")
    ax.set_ylabel(r"$\Delta t_{peri} / T_r - 1$")
    ax.legend(fontsize=7)
    plotting.save(fig, png, f"{result['potential']}: {n} test particles to t = {result['time']:.4g}"
                            f"; max |dE/E| {result['energy_max_change']:.2e}, max period error "
                            f"{result['period_max_error']:.2e}")


def targets(target, run_dir):
    """[(potential hint or None, snapshot files)] for the target."""
    if target in POTENTIALS:
        files = snap.snapshot_files(run_dir, target)
        if not files:
            raise SystemExit(f"no {target}_NNNN.hdf5 in {run_dir} (run {target}.yml first)")
        return [(target, files)]
    if target == "all":
        found = [(p, snap.snapshot_files(run_dir, p)) for p in POTENTIALS]
        found = [(p, f) for p, f in found if f]
        if not found:
            raise SystemExit(f"no snapshots of any potential in {run_dir}")
        return found
    if not os.path.exists(target):
        raise SystemExit(f"{target}: not a potential ({', '.join(POTENTIALS)}, all) nor a file")
    return [(None, sphere_scene.snapshot_series(target))]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("target", nargs="?", default="all",
                   help="potential name, 'all' (default) or a snapshot file")
    p.add_argument("--run-dir", default=None,
                   help="where the snapshots are (default: the current folder when it holds "
                        "some, else this scene's folder)")
    p.add_argument("--output-dir", default=None,
                   help="figures and JSON file (default: the snapshots' folder)")
    p.add_argument("--no-plot", action="store_true", help="skip the figures")
    args = p.parse_args()
    if args.run_dir is None:
        here = any(snap.snapshot_files(os.getcwd(), name) for name in POTENTIALS)
        args.run_dir = os.getcwd() if here else HERE
    jobs = targets(args.target, args.run_dir)
    results = []
    for hint, files in jobs:
        result, series = analyse_series(files, hint)
        out = args.output_dir or os.path.dirname(os.path.abspath(files[-1]))
        os.makedirs(out, exist_ok=True)
        if not args.no_plot:
            plot(result, series, os.path.join(out, f"orbits_{result['potential']}.png"))
        results.append((result, out))
    if len(results) == 1 and args.target != "all":
        result, out = results[0]
        norms.report(result, os.path.join(out, f"orbits_{result['potential']}_norms.json"))
        return 0
    combined = {}
    for key in ("energy_max_change", "angular_momentum_max_change", "period_max_error",
                "precession_max_error"):
        values = [r[key] for r, _ in results]
        combined[key] = max(values) if all(np.isfinite(values)) else float("nan")
    combined["potentials"] = [r["potential"] for r, _ in results]
    for r, _ in results:
        for key, value in r.items():
            if key != "potential":
                combined[f"{r['potential']}_{key}"] = value
    norms.report(combined, os.path.join(results[0][1], "orbits_norms.json"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
