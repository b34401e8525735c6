#!/usr/bin/python3
"""Initial conditions for the Evrard (1988) collapse: a cold gas sphere with rho ~ 1/r.

G = M = R = 1, gas at rest, u = 0.05 G M / R, gamma = 5/3.  Particles: the points of a
cell-centred cubic lattice of n^3 points on [-1, 1]^3 (--n, default 40, even, so no point sits
at the centre) that lie inside the unit sphere, moved radially from r to r^(3/2): a uniform
sphere has M(<r) ~ r^3, the target M(<r) = M r^2 / R^2, so r_new = r^(3/2) (N = 33,552 for
n = 40; 2,176 for n = 16, the CI size).  Equal masses M / N; smoothing lengths
h = eta (m / rho(r_new))^(1/3) with rho = M / (2 pi R^2 r) and eta = 1.2348 (SPH:resolution_eta).
The sphere sits at the centre (5, 5, 5) of an open box of side 10.
"""

import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))

from kestrel_py import cli, evrard, gravity, ic_writer, lattices  # noqa: E402

BOX = 10.0
CENTRE = np.array([5.0, 5.0, 5.0])


def make(n, M=1.0, R=1.0, u0=evrard.U0, eta=1.2348):
    if n % 2:
        raise ValueError("--n must be even (no lattice point at the centre)")
    pos, _ = lattices.cubic_lattice(n, lo=(-1.0, -1.0, -1.0), hi=(1.0, 1.0, 1.0))
    r = np.sqrt(np.sum(pos * pos, axis=1))
    keep = r < 1.0
    pos, r = pos[keep], r[keep]
    r_new = r ** 1.5
    pos = pos * (R * r_new / r)[:, None]
    count = pos.shape[0]
    mass = M / count
    rho = evrard.initial_density(R * r_new, M, R)
    h = eta * (mass / rho) ** (1.0 / 3.0)
    return pos, mass, h, np.full(count, u0)


def main():
    p = cli.ic_parser(__doc__.splitlines()[0], "evrard.hdf5")
    p.add_argument("--n", type=int, default=40,
                   help="lattice points per side of [-1, 1]^3 before the cut to the sphere "
                        "(even; default 40: N = 33,552; the CI test uses 16: N = 2,176)")
    p.add_argument("--virial-sample", type=int, default=2000,
                   help="particles for the direct-summation potential energy (default 2000)")
    args = p.parse_args()
    pos, mass, h, u = make(args.n)
    ic_writer.write_ic(args.output, pos + CENTRE, np.zeros_like(pos), mass, h, u, [BOX] * 3, 3)
    count = pos.shape[0]
    r = np.sqrt(np.sum(pos * pos, axis=1))
    radii = gravity.lagrangian_radii(pos, np.full(count, mass), np.zeros(3))
    pick = np.random.default_rng(args.seed).choice(count, min(count, args.virial_sample),
                                                   replace=False)
    w = gravity.direct_potential_energy(pos[pick], mass * count / pick.size)
    print(f"{args.output}: {count} gas particles ({args.n}^3 lattice cut to the sphere, "
          f"stretched r -> r^1.5), mass {mass:.6e}, u = {u[0]}, box {BOX:g} (centre "
          f"{CENTRE[0]:g})")
    print(f"  Lagrangian radii 10/50/90 %: {radii[0]:.4f}, {radii[1]:.4f}, {radii[2]:.4f} "
          f"(model sqrt(f): {math.sqrt(0.1):.4f}, {math.sqrt(0.5):.4f}, {math.sqrt(0.9):.4f}); "
          f"r_max = {r.max():.4f}")
    print(f"  E_pot = {w:.4f} (direct summation over {pick.size} particles; model "
          f"{evrard.initial_potential_energy():.4f}), E_int = {count * mass * u[0]:.4f}")


if __name__ == "__main__":
    main()
