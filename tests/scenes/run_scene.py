#!/usr/bin/python3
"""Regression test of one example scene: make small ICs, run kestrel, analyse, check bounds.

    run_scene.py --kestrel EXE --source-dir SRC --work-dir DIR --scene SodShock_3D
                 [--ic "--nx 16"] [--threads 1] [-P Section:key:value ...]
                 [--max KEY=BOUND ...] [--min KEY=BOUND ...] [--abs-max KEY=BOUND ...]

Steps: (1) empty DIR (made if missing) and copy the scene's parameter file into it; (2) run
examples/<scene>/makeIC.py with the --ic options (one string, split like a shell would) and
-o <the scene's IC file>; (3) run `kestrel --threads N <scene>.yml -P ...` in DIR; (4) run
examples/<scene>/analyse.py --no-plot --output-dir DIR on the highest-numbered snapshot and read
the JSON line it prints; (5) check every bound: --max KEY=B requires value <= B, --min KEY=B
requires value >= B, --abs-max KEY=B requires |value| <= B.  Each check prints measured value
against bound; a missing key, a null/NaN value or a violated bound fails the test (exit 1).
Any step that fails (non-zero exit) fails the test with its output shown.

Used by tests/scene_tests.cmake (ctest -R scene_); tests/scenes/determinism.py imports
run_case() from here.
"""

import argparse
import glob
import json
import math
import os
import re
import shlex
import shutil
import subprocess
import sys
import time

# scene -> (parameter file, IC file name, snapshot basename), as in examples/<scene>/
SCENES = {
    "SodShock_1D": ("sodShock.yml", "sodShock.hdf5", "sodShock"),
    "SodShock_2D": ("sodShock.yml", "sodShock.hdf5", "sodShock"),
    "SodShock_3D": ("sodShock.yml", "sodShock.hdf5", "sodShock"),
    "SedovBlast_3D": ("sedov.yml", "sedov.hdf5", "sedov"),
    "Noh_2D": ("noh.yml", "noh.hdf5", "noh"),
    "Noh_3D": ("noh.yml", "noh.hdf5", "noh"),
    "GreshoVortex_2D": ("greshoVortex.yml", "greshoVortex.hdf5", "greshoVortex"),
    "PlummerSphere_3D": ("plummer.yml", "plummer.hdf5", "plummer"),
    "HernquistSphere_3D": ("hernquist.yml", "hernquist.hdf5", "hernquist"),
    "EvrardCollapse_3D": ("evrard.yml", "evrard.hdf5", "evrard"),
    # One folder, one parameter file per potential: the scene is "folder:potential".
    "ExternalPotentialOrbits:point_mass": ("point_mass.yml", "point_mass.hdf5", "point_mass"),
    "ExternalPotentialOrbits:isothermal_sphere": ("isothermal_sphere.yml",
                                                  "isothermal_sphere.hdf5", "isothermal_sphere"),
    "ExternalPotentialOrbits:hernquist": ("hernquist.yml", "hernquist.hdf5", "hernquist"),
    "ExternalPotentialOrbits:nfw": ("nfw.yml", "nfw.hdf5", "nfw"),
}

PYTHON = sys.executable or "/usr/bin/python3"


class Failure(Exception):
    pass


def _run(cmd, cwd, what):
    """Run cmd in cwd; on failure raise Failure with the tail of its output."""
    print(f"[{what}] {' '.join(shlex.quote(c) for c in cmd)}", flush=True)
    t0 = time.monotonic()
    proc = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True)
    dt = time.monotonic() - t0
    if proc.returncode != 0:
        tail = "\n".join(proc.stdout.splitlines()[-40:])
        raise Failure(f"{what} failed (exit {proc.returncode}) after {dt:.1f} s:\n{tail}")
    return proc.stdout, dt


def run_case(kestrel, source_dir, work_dir, scene, ic_args="", threads=1, params=()):
    """Make ICs and run kestrel in a fresh work_dir.  Returns (final snapshot path, run output,
    wall seconds of the kestrel run)."""
    if scene not in SCENES:
        raise Failure(f"unknown scene '{scene}' (known: {', '.join(sorted(SCENES))})")
    yml, ic, basename = SCENES[scene]
    scene_dir = os.path.join(source_dir, "examples", scene.split(":")[0])
    if os.path.isdir(work_dir):
        shutil.rmtree(work_dir)
    os.makedirs(work_dir)
    shutil.copy(os.path.join(scene_dir, yml), work_dir)
    _run([PYTHON, os.path.join(scene_dir, "makeIC.py"), *shlex.split(ic_args), "-o", ic],
         work_dir, "makeIC")
    cmd = [kestrel, "--threads", str(threads), yml]
    for p in params:
        cmd += ["-P", p]
    out, dt = _run(cmd, work_dir, "kestrel")
    last = [line for line in out.splitlines() if line.strip()][-1:]
    if last:
        print(f"[kestrel] {last[0].strip()}")
    snaps = sorted(glob.glob(os.path.join(work_dir, f"{basename}_[0-9][0-9][0-9][0-9].hdf5")))
    if not snaps:
        raise Failure(f"no {basename}_NNNN.hdf5 snapshot written in {work_dir}")
    return snaps[-1], out, dt


def analyse(source_dir, work_dir, scene, snapshot):
    """Run the scene's analyse.py --no-plot; return the dict of its JSON line."""
    script = os.path.join(source_dir, "examples", scene.split(":")[0], "analyse.py")
    out, _ = _run([PYTHON, script, snapshot, "--output-dir", work_dir, "--no-plot"], work_dir,
                  "analyse")
    lines = [line for line in out.splitlines() if line.strip().startswith("{")]
    if len(lines) != 1:
        raise Failure(f"analyse.py printed {len(lines)} JSON lines, expected 1:\n{out}")
    return json.loads(lines[0])


def _bound(text):
    m = re.fullmatch(r"([A-Za-z_][A-Za-z0-9_]*)=(.+)", text)
    if not m:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got '{text}'")
    try:
        return m.group(1), float(m.group(2))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{m.group(2)}' is not a number") from None


def check(result, maxima, minima, abs_maxima):
    """Print each check; return the number of failed ones."""
    failed = 0
    checks = [(k, b, "<=", lambda v, b: v <= b) for k, b in maxima]
    checks += [(k, b, ">=", lambda v, b: v >= b) for k, b in minima]
    checks += [(k, b, "|.| <=", lambda v, b: abs(v) <= b) for k, b in abs_maxima]
    for key, bound, op, ok in checks:
        value = result.get(key)
        if not isinstance(value, (int, float)) or isinstance(value, bool) or math.isnan(value):
            print(f"FAIL  {key:28s} = {value!r} (missing or not a number; bound {op} {bound:g})")
            failed += 1
            continue
        good = ok(value, bound)
        failed += not good
        print(f"{'ok  ' if good else 'FAIL'}  {key:28s} = {value:<14.6g} bound {op} {bound:g}")
    return failed


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--kestrel", required=True, help="the kestrel executable")
    p.add_argument("--source-dir", required=True, help="Kestrel's source tree")
    p.add_argument("--work-dir", required=True, help="scratch directory (emptied first)")
    p.add_argument("--scene", required=True, choices=sorted(SCENES))
    p.add_argument("--ic", default="", help="makeIC.py options, one string (e.g. '--nx 16')")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("-P", dest="params", action="append", default=[],
                   metavar="Section:key:value", help="kestrel parameter override")
    p.add_argument("--max", dest="maxima", action="append", default=[], type=_bound,
                   metavar="KEY=B", help="require value <= B")
    p.add_argument("--min", dest="minima", action="append", default=[], type=_bound,
                   metavar="KEY=B", help="require value >= B")
    p.add_argument("--abs-max", dest="abs_maxima", action="append", default=[], type=_bound,
                   metavar="KEY=B", help="require |value| <= B")
    args = p.parse_args()
    kestrel = os.path.abspath(args.kestrel)
    args.source_dir = os.path.abspath(args.source_dir)
    try:
        snapshot, _, dt = run_case(kestrel, args.source_dir, args.work_dir, args.scene, args.ic,
                                   args.threads, args.params)
        result = analyse(args.source_dir, args.work_dir, args.scene, snapshot)
    except Failure as e:
        print(f"FAIL: {e}")
        return 1
    print(f"[analyse] {json.dumps(result, sort_keys=True)}")
    print(f"{args.scene}: {result.get('n_particles')} particles, t = {result.get('time')}, "
          f"kestrel {dt:.1f} s on {args.threads} thread(s)")
    if not (args.maxima or args.minima or args.abs_maxima):
        print("no bounds given: nothing checked")
        return 0
    failed = check(result, args.maxima, args.minima, args.abs_maxima)
    if failed:
        print(f"FAIL: {failed} bound(s) violated")
        return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
