#!/usr/bin/python3
"""Initial conditions for the Hernquist sphere in equilibrium: G = M = a = 1, PartType1 only.

N equal-mass particles (--n, default 1e5) from the isotropic distribution function of Hernquist
(1990, eq. 17): radii from the inverted M(<r) = M r^2 / (r + a)^2, truncated at r_t = 100 a
(98.03 % of M; particle mass 0.9803 / N), speeds by rejection against v^2 f(E); centre of mass
and mean velocity removed, placed at the centre of an open box of side 300 (--box).  Prints the
Lagrangian radii against the model's and the virial ratio 2K/|W| of a 2000-particle subsample
by direct summation.
"""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))

from kestrel_py import sphere_scene  # noqa: E402

if __name__ == "__main__":
    sys.exit(sphere_scene.ic_main("hernquist", __doc__.splitlines()[0], "hernquist.hdf5", 53.05))
