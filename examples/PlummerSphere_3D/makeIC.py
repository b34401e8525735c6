#!/usr/bin/python3
"""Initial conditions for the Plummer sphere in equilibrium: G = M = a = 1, PartType1 only.

N equal-mass particles (--n, default 1e5) from the isotropic Plummer distribution function
(Aarseth, Henon & Wielen 1974), truncated at the radius enclosing 99.9 % of M (r_t = 38.7 a;
particle mass 0.999 / N), centre of mass and mean velocity removed, placed at the centre of an
open box of side 200 (--box).  Prints the Lagrangian radii against the model's and the virial
ratio 2K/|W| of a 2000-particle subsample by direct summation.
"""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))

from kestrel_py import sphere_scene  # noqa: E402

if __name__ == "__main__":
    sys.exit(sphere_scene.ic_main("plummer", __doc__.splitlines()[0], "plummer.hdf5", 21.08))
