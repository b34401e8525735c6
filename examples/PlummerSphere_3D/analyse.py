#!/usr/bin/python3
"""Plummer sphere in equilibrium: Lagrangian radii of every snapshot, energy and virial ratio.

Reads all plummer_NNNN.hdf5 up to the given (default: the last) snapshot and statistics.txt next
to it; prints one JSON line (also in plummer_norms.json, keys in README.md) and draws
plummer.png (Lagrangian radii, energy change, density profile, virial ratio against time).
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools"))

from kestrel_py import sphere_scene  # noqa: E402

if __name__ == "__main__":
    sys.exit(sphere_scene.analysis_main("plummer", HERE, "plummer", "Plummer sphere"))
