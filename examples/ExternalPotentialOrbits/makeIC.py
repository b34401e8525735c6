#!/usr/bin/python3
"""Initial conditions for the external-potential orbit tests: 3 test particles per potential.

For each potential (point_mass, isothermal_sphere, hernquist, nfw; its parameters are read from
<potential>.yml in this folder, so the ICs and the run agree) three test particles (PartType1,
mass 1e-6, self-gravity off) start at apocentre r_a with the tangential speed that gives
pericentre r_p = 0.1, 0.25 and 0.5 r_a (v_a from energy and angular-momentum conservation), in
three differently inclined orbital planes (inclination 0, 60 and 120 degrees; the last one
retrograde about z).  r_a = 2 (0.5 for the NFW halo, whose r_s is 0.106).  The potential's
centre is the box centre (10, 10, 10) of an open box of side 20.  Writes <potential>.hdf5 and
prints each orbit's E, L, r_p, r_a, analytic radial period and apsidal angle.
"""

import argparse
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools"))

from kestrel_py import gravity  # noqa: E402

POTENTIALS = ("point_mass", "isothermal_sphere", "hernquist", "nfw")
APOCENTRE = {"point_mass": 2.0, "isothermal_sphere": 2.0, "hernquist": 2.0, "nfw": 0.5}
PERICENTRE_RATIOS = (0.1, 0.25, 0.5)
# (inclination, longitude of the node, argument of the apocentre) in degrees, per particle
ORIENTATIONS = ((0.0, 0.0, 0.0), (60.0, 30.0, 45.0), (120.0, 200.0, 100.0))
BOX = 20.0
MASS = 1e-6


def load_parameters(potential, params_file=None):
    """The YAML parameter file of a potential's run as a dict of sections."""
    import yaml
    path = params_file or os.path.join(HERE, f"{potential}.yml")
    with open(path) as f:
        return yaml.safe_load(f)


def potential_from_parameters(params, box_size=(BOX, BOX, BOX)):
    """The gravity.Potential a parameter file (dict of sections) describes."""
    name = params["Physics"]["external_potential"]
    section = params[gravity.EXTERNAL_POTENTIALS[name][0]]
    G = float(params.get("PhysicalConstants", {}).get("G", 1.0))
    return gravity.external_potential(name, section, G, box_size)


def rotation(inclination, node, argument):
    """The rotation taking the orbital frame (orbit in the x-y plane, apocentre on x) to the
    box frame: R_z(node) R_x(inclination) R_z(argument)."""
    def rz(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def rx(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])

    i, n, w = (math.radians(x) for x in (inclination, node, argument))
    return rz(n) @ rx(i) @ rz(w)


def orbits(potential, name):
    """Offsets from the centre, velocities and the analytic orbit data of the test particles."""
    r_a = APOCENTRE[name]
    pos, vel, info = [], [], []
    for ratio, orient in zip(PERICENTRE_RATIOS, ORIENTATIONS):
        r_p = ratio * r_a
        v_a = gravity.apocentre_velocity(potential, r_p, r_a)
        R = rotation(*orient)
        pos.append(R @ np.array([r_a, 0.0, 0.0]))
        vel.append(R @ np.array([0.0, v_a, 0.0]))
        E = 0.5 * v_a * v_a + float(potential.potential(r_a))
        L = r_a * v_a
        orbit = gravity.radial_period(potential, E, L)
        orbit.update(E=E, L=L, v_a=v_a)
        info.append(orbit)
    return np.array(pos), np.array(vel), info


def make(name, output, params_file=None):
    params = load_parameters(name, params_file)
    potential = potential_from_parameters(params)
    offsets, vel, info = orbits(potential, name)
    pos = offsets + np.asarray(potential.centre)
    gravity.write_collisionless_ic(output, pos, vel, np.full(len(pos), MASS), [BOX] * 3)
    print(f"{output}: {len(pos)} test particles in the {name} potential centred at "
          f"{tuple(float(c) for c in potential.centre)} (box {BOX:g})")
    for k, o in enumerate(info):
        print(f"  particle {k + 1}: E = {o['E']:.6f}, L = {o['L']:.6f}, r_p = {o['r_p']:.6f}, "
              f"r_a = {o['r_a']:.6f}, T_r = {o['T_r']:.6f}, dphi = {o['dphi']:.6f} "
              f"(precession {gravity.wrap_angle(o['dphi'] - 2 * math.pi):+.6f} per period)")
    return info


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--potential", choices=POTENTIALS + ("all",), default="all",
                   help="which potential's ICs to write (default: all four)")
    p.add_argument("--output", "-o", default=None,
                   help="IC file (default <potential>.hdf5; only with a single --potential)")
    p.add_argument("--params", default=None,
                   help="parameter file to take the potential from (default <potential>.yml "
                        "in this folder)")
    args = p.parse_args()
    names = POTENTIALS if args.potential == "all" else (args.potential,)
    if args.output and len(names) > 1:
        p.error("--output needs a single --potential")
    for name in names:
        make(name, args.output or f"{name}.hdf5", args.params)
    return 0


if __name__ == "__main__":
    sys.exit(main())
