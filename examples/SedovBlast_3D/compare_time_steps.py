#!/usr/bin/python3
"""Sedov blast with individual time steps (limiter on, the default) against one global step.

Runs kestrel on the same ICs (n^3 lattice, default 64^3) once with individual time steps for
each thread count of --threads (default 2), twice more with individual steps and other
limiters (at the largest thread count; --no-variants skips them):
  wake4   TimeIntegration:time_step_limiter_wake_up_ratio: 4, SWIFT's limiter: a sleeping
          particle is woken only when its step is more than 4 times an active neighbour's
          (the default wakes it at more than 2 times);
  ratio2  TimeIntegration:time_step_limiter_ratio: 2, the strictest: neighbours' steps within a
          factor 2 instead of 4,
once with individual steps and TimeIntegration:neighbour_consistent_kick: false (the plain
KDK kick, "plainkick", at the largest thread count; --no-plain-kick skips it): what the
neighbour-consistent kick costs in time and saves in energy,
and once with TimeIntegration:global_time_step: true (at the largest thread count; --no-global
skips it), and with --energy-matched once more with the global step on ICs whose blast energy
is raised (or lowered) so that the run ends with the total energy the individual-step run ends
with: L1(rho) moves with the energy a run gains or loses (docs/accuracy.md), so this run tells
how much of the L1 difference between the two time steppings is their different energy error,
analysed against the Sedov-Taylor solution for E = 1 like the others,
analyses each final snapshot with analyse.py against the Sedov-Taylor solution, and reports
per run: steps, particle updates
(the sum of timesteps.txt's `updates` column) and their fraction of N x steps, tree rebuilds,
wall time (kestrel's own, from start-up to exit), L1(rho), shock-radius error, peak density and
the total-energy change. With several thread counts it also gives the parallel efficiency.
Against the global step it gives the ratios of the particle updates, of the wall time, of the
interactions (timesteps.txt's `interactions`: density and force pairs inside a support) and of
the steps' wall time alone (its `wall_ms`: no start-up, snapshots or statistics). The steps'
time per update splits the gap between the update ratio and the step-time gain in two: the
individual run's steps with every particle active (the global step's mix of particles) against
the global step's, and its other steps against those. The second part is mostly the sparse
steps' own costs, not the mix of particles active in them: timed by kind of work and of
particle (docs/performance.md, 2026-12-25), a blast particle's density and force cost about
what they cost in the global step, while the neighbour-consistent kick's collections and sums,
the drifts of the cells read, the rebuilds and the limiter's wake-ups cost more per update in
the sparse steps than in the full ones. The plain-kick run gives the consistent kick's part,
and each run's task_times.txt the steps' thread time per update by kind of task (printed as a
table: drifts, density and force loops, ghosts, kicks, time steps, the limiter, rebuilds, and
the rest).

Writes, in the work folder (default examples/SedovBlast_3D/compare_n<N>/):
  compare_time_steps.json   everything above, one object per run
  sedov_time_steps.png      density against r for the runs and the exact solution, and the
                            relative total-energy change against time from statistics.txt

Example: examples/SedovBlast_3D/compare_time_steps.py --n 64 --threads 1,2
"""

import argparse
import json
import os
import re
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tools"))

from kestrel_py import snapshot as snap  # noqa: E402

PYTHON = "/usr/bin/python3"

# The other limiters run beside the default (-P overrides).
VARIANTS = {"wake4": "TimeIntegration:time_step_limiter_wake_up_ratio:4",
            "ratio2": "TimeIntegration:time_step_limiter_ratio:2"}
# The individual steps with the plain KDK kick instead of the neighbour-consistent one.
PLAIN_KICK = "TimeIntegration:neighbour_consistent_kick:0"


def run(name, folder, ic, threads, kestrel, overrides):
    os.makedirs(folder, exist_ok=True)
    link = os.path.join(folder, "sedov.hdf5")
    if not os.path.exists(link):
        os.symlink(os.path.abspath(ic), link)
    cmd = [kestrel, "--threads", str(threads), os.path.join(HERE, "sedov.yml")]
    for o in overrides:
        cmd += ["-P", o]
    print(f"[{name}] {' '.join(cmd)}  (in {folder})", flush=True)
    start = time.monotonic()
    with open(os.path.join(folder, "kestrel.log"), "w") as log:
        subprocess.run(cmd, cwd=folder, check=True, stdout=log, stderr=subprocess.STDOUT)
    wall = time.monotonic() - start
    finished = ""
    with open(os.path.join(folder, "kestrel.log")) as f:
        for line in f:
            if line.startswith("Run finished"):
                finished = line.strip()
    # "1h02m", "4m23s" or "27.8s" (src/app/simulation.cpp format_duration)
    kestrel_wall = wall
    m = re.search(r"(?:(\d+)h)?(?:(\d+)m)?(?:([0-9.]+)s)? wall time", finished)
    if m and any(m.groups()):
        h, mi, sec = (float(g) if g else 0.0 for g in m.groups())
        kestrel_wall = 3600 * h + 60 * mi + sec
    m = re.search(r"([0-9]+) tree rebuilds", finished)
    rebuilds = int(m.group(1)) if m else None
    steps = snap.read_timesteps(os.path.join(folder, "timesteps.txt"))
    task_seconds = snap.read_task_times(os.path.join(folder, "task_times.txt"))
    analysis = subprocess.run([PYTHON, os.path.join(HERE, "analyse.py"),
                               os.path.join(folder, "sedov_0001.hdf5"), "--no-plot",
                               "--output-dir", folder], check=True, capture_output=True, text=True)
    norms = json.loads(analysis.stdout.strip().splitlines()[-1])
    n = norms["n_particles"]
    updates = int(steps["updates"].sum())
    # The steps in which every particle is active (all of the global step's): their cost per
    # update compares the two time steppings at the same mix of particles.
    full = steps["updates"] == n
    return {"run": name, "threads": threads, "steps": int(steps["step"].size),
            "full_steps": int(full.sum()),
            "full_step_updates": int(steps["updates"][full].sum()),
            "full_step_wall_s": float(steps["wall_ms"][full].sum()) / 1e3,
            "particle_updates": updates,
            "updates_fraction_of_N_steps": updates / (n * max(steps["step"].size, 1)),
            "tree_rebuilds": rebuilds, "wall_s": kestrel_wall,
            # The steps alone (timesteps.txt's wall_ms): without the start-up, the initial
            # density and force, the snapshots and statistics.txt, which both runs pay alike.
            "step_wall_s": float(steps["wall_ms"].sum()) / 1e3,
            "interactions": int(steps["interactions"].sum()), "folder": folder,
            "task_seconds": task_seconds, **norms}


def print_task_costs(runs):
    """The steps' thread time per update by kind of task (task_times.txt), for each run at the
    largest thread count: where the individual steps' extra cost per update goes."""
    top = max(r["threads"] for r in runs)
    shown = [r for r in runs if r["threads"] == top and r["run"] in ("individual", "plainkick",
                                                                     "global")]
    kinds = [k for k in shown[0]["task_seconds"] if any(r["task_seconds"].get(k, 0) > 0
                                                         for r in shown)]
    print(f"\nthe steps' thread time per update, us, by kind of task ({top} threads; "
          f"task_times.txt):")
    print(f"{'kind':>24}" + "".join(f"{r['run']:>12}" for r in shown))
    for k in kinds + ["all"]:
        cells = []
        for r in shown:
            sec = (sum(r["task_seconds"].values()) if k == "all"
                   else r["task_seconds"].get(k, 0.0))
            cells.append(f"{1e6 * sec / r['particle_updates']:>12.3f}")
        print(f"{k:>24}" + "".join(cells))


def plot(runs, png):
    from kestrel_py import plotting, sedov
    from kestrel_py.plotting import binned_mean
    fig, axes = plotting.figure(1, 2, 12, 4.5)
    ax_rho, ax_e = axes[0, 0], axes[0, 1]
    re_ = np.linspace(0.0, 0.5, 2001)
    drawn_exact = False
    for r in runs:
        s = snap.read_snapshot(os.path.join(r["folder"], "sedov_0001.hdf5"))
        d = snap.radial_offsets(s.coordinates, (0.5, 0.5, 0.5), s.box_size, 3, periodic=True)
        rad = np.sqrt(np.sum(d * d, axis=1))
        label = f"{r['run']} ({r['threads']} thr): L1 {r['L1_rho']:.3f}, {r['wall_s']:.1f} s"
        centres, mean, _, _, _ = binned_mean(rad, s.densities, 100, (0.0, 0.5))
        ax_rho.plot(centres, mean, "-", lw=1.2, label=label)
        if not drawn_exact:
            g = s.adiabatic_index(5.0 / 3.0)
            rho_e, _, _ = sedov.profiles(re_, s.time, 1.0, 1.0, g, 3, 1e-6)
            ax_rho.plot(re_, rho_e, "k--", lw=1.0, label="Sedov-Taylor")
            drawn_exact = True
        st = snap.read_statistics(os.path.join(r["folder"], "statistics.txt"))
        e = st["E_tot"]
        ax_e.plot(st["Time"], (e - e[0]) / abs(e[0]), lw=1.2,
                  label=f"{r['run']}: {r['particle_updates']:.3g} updates")
    ax_rho.set_xlabel("r")
    ax_rho.set_ylabel(r"binned mean density $\rho$")
    ax_rho.set_xlim(0.0, 0.5)
    ax_rho.legend(fontsize=7, loc="upper left")
    ax_e.set_xlabel("time")
    ax_e.set_ylabel(r"$(E_{tot} - E_{tot}(0)) / E_{tot}(0)$")
    ax_e.legend(fontsize=7)
    plotting.save(fig, png, f"Sedov 3D, N = {runs[0]['n_particles']}: individual time steps "
                            "against one global step")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=64, help="particles per side (default 64)")
    p.add_argument("--threads", default="2", help="thread counts for the individual-step runs")
    p.add_argument("--no-global", action="store_true", help="skip the global-step run")
    p.add_argument("--no-variants", action="store_true",
                   help="skip the runs with other limiters (wake4, ratio2)")
    p.add_argument("--no-plain-kick", action="store_true",
                   help="skip the run with TimeIntegration:neighbour_consistent_kick: false")
    p.add_argument("--energy-matched", action="store_true",
                   help="also run the global step with the blast energy that makes it end with "
                        "the individual-step run's total energy")
    p.add_argument("--work-dir", default=None)
    p.add_argument("--kestrel", default=os.path.join(ROOT, "build", "kestrel"))
    args = p.parse_args()
    threads = [int(t) for t in args.threads.split(",")]
    work = os.path.abspath(args.work_dir or os.path.join(HERE, f"compare_n{args.n}"))
    os.makedirs(work, exist_ok=True)
    ic = os.path.join(work, "sedov.hdf5")
    if not os.path.exists(ic):
        subprocess.run([PYTHON, os.path.join(HERE, "makeIC.py"), "--n", str(args.n), "-o", ic],
                       check=True)
    runs = [run("individual", os.path.join(work, f"individual_{t}threads"), ic, t, args.kestrel,
                []) for t in threads]
    if not args.no_variants:
        for name, override in VARIANTS.items():
            runs.append(run(name, os.path.join(work, f"{name}_{max(threads)}threads"), ic,
                            max(threads), args.kestrel, [override]))
    if not args.no_plain_kick:
        runs.append(run("plainkick", os.path.join(work, f"plainkick_{max(threads)}threads"), ic,
                        max(threads), args.kestrel, [PLAIN_KICK]))
    if not args.no_global:
        runs.append(run("global", os.path.join(work, f"global_{max(threads)}threads"), ic,
                        max(threads), args.kestrel, ["TimeIntegration:global_time_step:1"]))
    one = {r["threads"]: r for r in runs if r["run"] == "individual"}
    for r in runs:
        r["blast_energy"] = 1.0
    if args.energy_matched and not args.no_global:
        # E_tot(t_end) / E_blast = 1 + energy_change; the global step's relative change hardly
        # depends on a blast energy this close to 1 (-7.68e-4 for 1 and 1.00125 at 64^3).
        glob = next(r for r in runs if r["run"] == "global")
        ind = one[max(threads)]
        energy = (1.0 + ind["energy_change"]) / (1.0 + glob["energy_change"])
        ic_matched = os.path.join(work, f"sedov_E{energy:.6f}.hdf5")
        if not os.path.exists(ic_matched):
            subprocess.run([PYTHON, os.path.join(HERE, "makeIC.py"), "--n", str(args.n),
                            "--energy", f"{energy:.6f}", "-o", ic_matched], check=True)
        matched = run("matched", os.path.join(work, f"global_E{energy:.6f}_{max(threads)}threads"),
                      ic_matched, max(threads), args.kestrel,
                      ["TimeIntegration:global_time_step:1"])
        matched["blast_energy"] = float(f"{energy:.6f}")
        runs.append(matched)
    for r in runs:  # the end's total energy against the exact solution's E = 1
        r["energy_end_minus_1"] = r["blast_energy"] * (1.0 + r["energy_change"]) - 1.0
    print(f"\nSedov 3D, N = {runs[0]['n_particles']} ({args.n}^3), t = 0.05")
    print(f"{'run':>10} {'thr':>3} {'steps':>6} {'updates':>11} {'upd/(N st)':>10} "
          f"{'rebuilds':>8} {'wall s':>7} {'eff':>5} {'L1_rho':>7} {'R_s err':>8} {'peak':>6} "
          f"{'dE/E':>10}")
    for r in runs:
        eff = ""
        if r["run"] == "individual" and len(one) > 1:
            t0 = min(one)
            r["parallel_efficiency"] = one[t0]["wall_s"] * t0 / (r["wall_s"] * r["threads"])
            eff = f"{r['parallel_efficiency']:.2f}"
        print(f"{r['run']:>10} {r['threads']:>3} {r['steps']:>6} {r['particle_updates']:>11} "
              f"{r['updates_fraction_of_N_steps']:>10.3f} {r['tree_rebuilds']:>8} "
              f"{r['wall_s']:>7.1f} {eff:>5} {r['L1_rho']:>7.3f} {r['shock_radius_error']:>+8.3f} "
              f"{r['peak_density']:>6.2f} {r['energy_change']:>+10.2e}")
    glob = [r for r in runs if r["run"] == "global"]
    if glob:
        ind = one[glob[0]["threads"]]
        ratio_updates = glob[0]["particle_updates"] / ind["particle_updates"]
        ratio_wall = glob[0]["wall_s"] / ind["wall_s"]
        ratio_steps = glob[0]["step_wall_s"] / ind["step_wall_s"]
        ratio_interactions = glob[0]["interactions"] / ind["interactions"]
        print(f"global / individual: {ratio_updates:.2f} x the particle updates, "
              f"{ratio_wall:.2f} x the wall time ({ind['threads']} threads); "
              f"{ratio_interactions:.2f} x the interactions, {ratio_steps:.2f} x the steps' "
              f"wall time ({glob[0]['step_wall_s']:.1f} s against {ind['step_wall_s']:.1f} s)")
        # The steps' cost per update, and what makes the step-time gain smaller than the
        # update ratio: the individual run's steps with every particle active (the global
        # step's mix of particles) against the global step's, and its other steps against
        # those (mostly the sparse steps' own costs: docs/performance.md, 2026-12-25).
        cost = {"global_us": 1e6 * glob[0]["step_wall_s"] / glob[0]["particle_updates"],
                "individual_us": 1e6 * ind["step_wall_s"] / ind["particle_updates"]}
        if ind["full_step_updates"] > 0:
            cost["individual_all_active_us"] = (1e6 * ind["full_step_wall_s"]
                                                / ind["full_step_updates"])
            own = cost["individual_all_active_us"] / cost["global_us"]
            mix = cost["individual_us"] / cost["individual_all_active_us"]
            print(f"steps' time per update: global {cost['global_us']:.3f} us, individual "
                  f"{cost['individual_us']:.3f} us ({cost['individual_us'] / cost['global_us']:.2f}"
                  f" x); in the individual run's {ind['full_steps']} steps with every particle "
                  f"active {cost['individual_all_active_us']:.3f} us ({own:.2f} x the global "
                  f"step's), and {mix:.2f} x that over all its steps (the sparse steps' own "
                  f"costs, and the particles active in them)")
        plain = [r for r in runs if r["run"] == "plainkick"]
        if plain:
            r = plain[0]
            cost["plain_kick_us"] = 1e6 * r["step_wall_s"] / r["particle_updates"]
            cost["consistent_kick_share"] = 1.0 - r["step_wall_s"] / ind["step_wall_s"]
            print(f"with the plain kick (TimeIntegration:neighbour_consistent_kick: false): "
                  f"{cost['plain_kick_us']:.3f} us per update "
                  f"({cost['plain_kick_us'] / cost['global_us']:.2f} x the global step's), "
                  f"{glob[0]['step_wall_s'] / r['step_wall_s']:.2f} x less step time than the "
                  f"global step for {glob[0]['particle_updates'] / r['particle_updates']:.2f} x "
                  f"fewer updates; the consistent kick takes "
                  f"{100 * cost['consistent_kick_share']:.0f} % of the default's step time, "
                  f"dE/E {ind['energy_change']:+.2e} with it against {r['energy_change']:+.2e}")
        for r in runs:
            r["global_over_individual"] = {"updates": ratio_updates, "wall": ratio_wall,
                                           "interactions": ratio_interactions,
                                           "step_wall": ratio_steps}
            r["step_cost_per_update"] = cost
        for r in runs:
            if r["run"] in VARIANTS:
                r["global_over_this"] = {
                    "updates": glob[0]["particle_updates"] / r["particle_updates"],
                    "wall": glob[0]["wall_s"] / r["wall_s"]}
                print(f"global / {r['run']}: {r['global_over_this']['updates']:.2f} x the "
                      f"particle updates, {r['global_over_this']['wall']:.2f} x the wall time")
    print_task_costs(runs)
    matched = [r for r in runs if r["run"] == "matched"]
    if matched:
        m, ind = matched[0], one[max(threads)]
        print(f"global step with blast energy {m['blast_energy']:.6f}: ends at E_tot - 1 = "
              f"{m['energy_end_minus_1']:+.2e} (individual {ind['energy_end_minus_1']:+.2e}), "
              f"L1_rho {m['L1_rho']:.5f} against the individual run's {ind['L1_rho']:.5f}")
        glob = next(r for r in runs if r["run"] == "global")
        gap = abs(ind["energy_end_minus_1"] - glob["energy_end_minus_1"])
        if abs(m["energy_end_minus_1"] - ind["energy_end_minus_1"]) > 0.1 * gap:
            print("warning: the matched run missed the individual run's end energy by more "
                  "than a tenth of the gap it was to close (the global step's relative energy "
                  "change depends on the blast energy more than assumed)")
    with open(os.path.join(work, "compare_time_steps.json"), "w") as f:
        json.dump(runs, f, indent=1)
    plot(runs, os.path.join(work, "sedov_time_steps.png"))
    print(f"wrote {work}/compare_time_steps.json and sedov_time_steps.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
