#!/usr/bin/python3
"""Evrard collapse: energies against time, and the profiles near t = 0.8, against the 1D reference.

Reads statistics.txt next to the snapshot (E_kin, E_int, E_pot, E_tot against time) and, of the
snapshots evrard_NNNN.hdf5 up to the given one (default: the last), the one nearest to
--profile-time (0.8): gas density, radial velocity and entropy A = P / rho^gamma against r
about the gas centre of mass.  The reference (evrard_reference.txt, written by
`tools/kestrel_py/evrard.py`: a 1D Lagrangian solution with 2000 shells, see README.md) gives
the energy curves and the profiles at t = 0.8.

Prints ONE JSON line (also in evrard_norms.json; keys in README.md).  Figures: evrard.png
(profiles) and evrard_energy.png (energies).
"""

import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools"))

from kestrel_py import cli, evrard, gravity, norms, sphere_scene  # noqa: E402
from kestrel_py import snapshot as snap  # noqa: E402

GAMMA = 5.0 / 3.0
REFERENCE = os.path.join(HERE, "evrard_reference.txt")
R_RANGE = (0.01, 1.0)   # radii of the profile norms (and the reference must reach there)


def energies(stats, ref_energies, gamma):
    t = stats["Time"]
    out = {"energy_change": None, "energy_max_change": None, "time_max_E_int": None,
           "E_int_max": None, "time_min_E_pot": None, "E_pot_min": None,
           "virial_ratio_final": None, "E_kin_final": None, "E_int_final": None,
           "E_pot_final": None, "L1_E_kin": None, "L1_E_int": None, "L1_E_pot": None}
    if not t.size:
        return out
    e = stats["E_tot"]
    de = (e - e[0]) / abs(e[0])
    i_int = int(np.argmax(stats["E_int"]))
    i_pot = int(np.argmin(stats["E_pot"]))
    out.update({
        "energy_change": float(de[-1]), "energy_max_change": float(np.max(np.abs(de))),
        "time_max_E_int": float(t[i_int]), "E_int_max": float(stats["E_int"][i_int]),
        "time_min_E_pot": float(t[i_pot]), "E_pot_min": float(stats["E_pot"][i_pot]),
        # 2 K + 3 (gamma - 1) U + W = 0 in virial equilibrium
        "virial_ratio_final": float((2.0 * stats["E_kin"][-1]
                                     + 3.0 * (gamma - 1.0) * stats["E_int"][-1])
                                    / abs(stats["E_pot"][-1])),
        "E_kin_final": float(stats["E_kin"][-1]), "E_int_final": float(stats["E_int"][-1]),
        "E_pot_final": float(stats["E_pot"][-1])})
    if ref_energies is not None:
        inside = t <= ref_energies["t"][-1] + 1e-9
        for key in ("E_kin", "E_int", "E_pot"):
            ref = np.interp(t[inside], ref_energies["t"], ref_energies[key])
            out[f"L1_{key}"] = norms.l1(stats[key][inside], ref)
    return out


def profiles(s, gamma):
    s.require("coordinates", "velocities", "masses", "densities")
    c = gravity.centre_of_mass(s.coordinates, s.masses)
    d = s.coordinates - c
    r = np.sqrt(np.sum(d * d, axis=1))
    vc = np.sum(s.velocities * s.masses[:, None], axis=0) / np.sum(s.masses)
    with np.errstate(invalid="ignore", divide="ignore"):
        v_r = np.where(r > 0, np.sum((s.velocities - vc) * d, axis=1) / r, 0.0)
    p = s.pressure(gamma)
    entropy = p / s.densities ** gamma
    return r, v_r, s.densities, entropy


def profile_norms(fields, ref):
    r, v_r, rho, entropy = fields
    out = {"L1_log_rho": None, "L1_v": None, "L1_log_A": None}
    if ref is None:
        return out
    lo, hi = R_RANGE
    hi = min(hi, float(ref["r"][-1]))
    sel = (r >= lo) & (r <= hi)
    if not np.any(sel):
        return out
    lr = np.log(ref["r"])
    out["L1_log_rho"] = norms.l1(np.log10(rho[sel]),
                                 np.interp(np.log(r[sel]), lr, np.log10(ref["rho"])))
    out["L1_v"] = norms.l1(v_r[sel], np.interp(np.log(r[sel]), lr, ref["v"]))
    out["L1_log_A"] = norms.l1(np.log10(entropy[sel]),
                               np.interp(np.log(r[sel]), lr, np.log10(ref["A"])))
    return out


def plot_profiles(s, fields, ref, png):
    from kestrel_py import plotting
    r, v_r, rho, entropy = fields
    fig, axes = plotting.figure(1, 3, 14, 4.5)
    rng = (np.log10(R_RANGE[0]) - 0.5, np.log10(3.0))
    panels = [(rho, "rho", r"density $\rho$", True), (v_r, "v", r"radial velocity $v_r$", False),
              (entropy, "A", r"entropy $A = P / \rho^\gamma$", True)]
    for ax, (y, key, label, logy) in zip(axes[0], panels):
        lr = np.log10(np.maximum(r, 1e-6))
        plotting.particles_vs_exact(ax, lr, np.log10(y) if logy else y,
                                    None if ref is None else np.log10(ref["r"]),
                                    None if ref is None else (np.log10(ref[key]) if logy
                                                              else ref[key]),
                                    ylabel=("log10 " if logy else "") + label,
                                    xlabel="log10 r", bins=60, range=rng)
        ax.set_xlim(*rng)
    axes[0, 0].legend(fontsize=7, loc="lower left")
    title = f"Evrard collapse  t = {s.time:.4g}, N = {s.count}"
    title += "" if ref is None else f" (red: 1D reference at t = {ref['t']:g})"
    plotting.save(fig, png, title)


def plot_energy(stats, ref_energies, result, png):
    from kestrel_py import plotting
    fig, axes = plotting.figure(1, 1, 7, 4.5)
    ax = axes[0, 0]
    for k, key in enumerate(("E_kin", "E_int", "E_pot", "E_tot")):
        ax.plot(stats["Time"], stats[key], "-", color=f"C{k}", lw=1.5 if key == "E_tot" else 1.0,
                label=key)
        if ref_energies is not None:
            ax.plot(ref_energies["t"], ref_energies[key], "--", color=f"C{k}", lw=0.8)
    ax.set_xlabel("time")
    ax.set_ylabel("energy")
    ax.legend(fontsize=8)
    title = f"Evrard collapse: E_tot change {result['energy_change']:+.2e}"
    if ref_energies is not None:
        title += " (dashed: 1D reference)"
    plotting.save(fig, png, title)


def main():
    parser = cli.analysis_parser("Evrard collapse: energies and profiles", HERE, "evrard",
                                 "evrard")
    parser.add_argument("--statistics", default=None,
                        help="statistics file (default: statistics.txt next to the snapshot)")
    parser.add_argument("--reference", default=REFERENCE,
                        help="1D reference (default: evrard_reference.txt here; 'none' for none)")
    parser.add_argument("--profile-time", type=float, default=0.8,
                        help="time of the profiles (the nearest snapshot is used; default 0.8)")
    args = cli.resolve(parser.parse_args())
    if args.statistics is None:
        args.statistics = os.path.join(os.path.dirname(os.path.abspath(args.snapshot)),
                                       "statistics.txt")
    ref = ref_energies = None
    if args.reference != "none" and os.path.exists(args.reference):
        ref, ref_energies = evrard.read_reference(args.reference)
    files = sphere_scene.snapshot_series(args.snapshot)
    times = [snap.snapshot_time(f) for f in files]
    pick = files[int(np.argmin(np.abs(np.array(times) - args.profile_time)))]
    final = snap.read_snapshot(args.snapshot)
    s = snap.read_snapshot(pick)
    gamma = s.adiabatic_index(GAMMA)
    fields = profiles(s, gamma)
    result = {"time": final.time, "n_particles": final.count, "profile_time": s.time,
              "reference": ref is not None,
              "reference_time": None if ref is None else ref["t"]}
    if ref is not None and abs(s.time - ref["t"]) > 0.02:
        print(f"warning: profiles at t = {s.time:.4g}, the reference is at t = {ref['t']:g}",
              file=sys.stderr)
    result.update(profile_norms(fields, ref))
    stats = None
    if os.path.exists(args.statistics):
        stats = snap.read_statistics(args.statistics)
        result.update(energies(stats, ref_energies, gamma))
    else:
        result.update(energies({"Time": np.zeros(0)}, None, gamma))
    if ref_energies is not None:
        i = int(np.argmax(ref_energies["E_int"]))
        result["E_int_max_reference"] = float(ref_energies["E_int"][i])
        result["time_max_E_int_reference"] = float(ref_energies["t"][i])
        j = int(np.argmin(ref_energies["E_pot"]))
        result["E_pot_min_reference"] = float(ref_energies["E_pot"][j])
        result["time_min_E_pot_reference"] = float(ref_energies["t"][j])
        result["virial_ratio_final_reference"] = float(
            (2.0 * ref_energies["E_kin"][-1] + 3.0 * (gamma - 1.0) * ref_energies["E_int"][-1])
            / abs(ref_energies["E_pot"][-1]))
    if not args.no_plot:
        plot_profiles(s, fields, ref, args.png)
        if stats is not None and stats["Time"].size:
            plot_energy(stats, ref_energies, result,
                        os.path.join(args.output_dir, "evrard_energy.png"))
    norms.report(result, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
