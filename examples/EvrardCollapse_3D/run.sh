#!/bin/bash
# Makes the ICs (if missing), runs Kestrel and analyses the snapshots; the environment
# variables KESTREL, THREADS, PYTHON and MAKEIC_ARGS are described in ../run_scene.sh.
exec "$(dirname "$0")/../run_scene.sh" "$(dirname "$0")" evrard.hdf5 evrard.yml analyse.py
