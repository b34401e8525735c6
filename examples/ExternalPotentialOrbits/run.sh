#!/bin/bash
# Orbits in the external potentials: for each of point_mass, isothermal_sphere, hernquist and
# nfw (or only those named as arguments: run.sh nfw hernquist) makes the ICs if missing, runs
# Kestrel with <potential>.yml and analyses the snapshots; then the summary of all of them.
# Environment: KESTREL (default ../../build/kestrel), THREADS (default 2), PYTHON (default
# /usr/bin/python3), as in ../run_scene.sh.
set -euo pipefail
cd "$(dirname "$0")"
PYTHON=${PYTHON:-/usr/bin/python3}
potentials=("$@")
[ ${#potentials[@]} -gt 0 ] || potentials=(point_mass isothermal_sphere hernquist nfw)
for p in "${potentials[@]}"; do
  if [ ! -e "$p.hdf5" ]; then
    echo "Generating initial conditions for $p"
    "$PYTHON" makeIC.py --potential "$p"
  fi
  "${KESTREL:-../../build/kestrel}" --threads "${THREADS:-2}" "$p.yml"
  "$PYTHON" analyse.py "$p"
done
"$PYTHON" analyse.py all
