"""Reading Kestrel (SWIFT-layout) snapshots and statistics.txt.

Values are returned as stored, in the run's internal units (Kestrel's snapshots use the internal
units unless Snapshots:UnitX_in_cgs is set; the scenes here all use cgs = 1 internally).
"""

import glob
import os
import re
from dataclasses import dataclass, field

import h5py
import numpy as np

# Dataset names in SWIFT's snapshots, and the names used for them here.
GAS_FIELDS = {
    "Coordinates": "coordinates",
    "Velocities": "velocities",
    "Masses": "masses",
    "Densities": "densities",
    "Pressures": "pressures",
    "InternalEnergies": "internal_energies",
    "SmoothingLengths": "smoothing_lengths",
    "ParticleIDs": "ids",
    "Entropies": "entropies",
    "Potentials": "potentials",
    "Accelerations": "accelerations",
}

# The datasets read for the other particle types (PartType1 dark matter, PartType4 stars).
COLLISIONLESS_FIELDS = {
    "Coordinates": "coordinates",
    "Velocities": "velocities",
    "Masses": "masses",
    "ParticleIDs": "ids",
    "Potentials": "potentials",
    "Accelerations": "accelerations",
    "Softenings": "softenings",
}


@dataclass
class Snapshot:
    filename: str
    time: float
    box_size: np.ndarray
    dimension: int
    gamma: float = None            # HydroScheme "Adiabatic index", when the file has it
    periodic: bool = None
    coordinates: np.ndarray = None
    velocities: np.ndarray = None
    masses: np.ndarray = None
    densities: np.ndarray = None
    pressures: np.ndarray = None
    internal_energies: np.ndarray = None
    smoothing_lengths: np.ndarray = None
    ids: np.ndarray = None
    entropies: np.ndarray = None
    potentials: np.ndarray = None     # specific potential (with gravity on)
    accelerations: np.ndarray = None  # (N, 3), with gravity on
    softenings: np.ndarray = None
    part_type: int = 0                # the PartType<t> group the particle arrays come from
    attributes: dict = field(default_factory=dict)  # all Header attributes

    @property
    def count(self):
        return 0 if self.coordinates is None else self.coordinates.shape[0]

    def adiabatic_index(self, default):
        """The scene's gamma, unless the file's differs from it beyond float32 rounding."""
        if self.gamma is None or abs(self.gamma - default) <= 1e-6 * default:
            return default
        return self.gamma

    def pressure(self, gamma=None):
        """The Pressures dataset, or (gamma - 1) rho u when the file has none."""
        if self.pressures is not None:
            return self.pressures
        g = gamma if gamma is not None else self.gamma
        if g is None or self.densities is None or self.internal_energies is None:
            raise KeyError(f"{self.filename}: no Pressures, and no way to compute them")
        return (g - 1.0) * self.densities * self.internal_energies

    def require(self, *names):
        for n in names:
            if getattr(self, n) is None:
                inverse = {v: k for k, v in GAS_FIELDS.items()}
                inverse.update({v: k for k, v in COLLISIONLESS_FIELDS.items()})
                raise KeyError(f"{self.filename}: PartType{self.part_type}/{inverse.get(n, n)} "
                               "is missing")


def _scalar(v):
    return np.ravel(np.asarray(v))[0].item()


def read_snapshot(filename, part_type=0):
    """Read the header and the particles of one type of a snapshot: the gas (PartType0, the
    default) or, with part_type=1 or 4, the dark matter or stars (Coordinates, Velocities,
    Masses, ParticleIDs and, when present, Potentials, Accelerations, Softenings).  A type the
    file does not have gives a Snapshot with count 0."""
    with h5py.File(filename, "r") as f:
        hd = f["Header"]
        attrs = {k: hd.attrs[k] for k in hd.attrs}
        box = np.broadcast_to(np.asarray(attrs.get("BoxSize", 1.0), dtype=np.float64),
                              (3,)).copy()
        dimension = int(_scalar(attrs.get("Dimension", 3)))
        snap = Snapshot(filename=str(filename), time=float(_scalar(attrs.get("Time", 0.0))),
                        box_size=box, dimension=dimension, attributes=attrs,
                        part_type=int(part_type))
        if "HydroScheme" in f and "Adiabatic index" in f["HydroScheme"].attrs:
            snap.gamma = float(_scalar(f["HydroScheme"].attrs["Adiabatic index"]))
        if "Parameters" in f and "InitialConditions:periodic" in f["Parameters"].attrs:
            value = _scalar(f["Parameters"].attrs["InitialConditions:periodic"])
            if isinstance(value, bytes):
                value = value.decode()
            text = str(value).strip().lower()
            if text in ("1", "true", "yes", "on"):
                snap.periodic = True
            elif text in ("0", "false", "no", "off"):
                snap.periodic = False
        group = f"PartType{int(part_type)}"
        fields = GAS_FIELDS if int(part_type) == 0 else COLLISIONLESS_FIELDS
        if group in f:
            g = f[group]
            for dataset, name in fields.items():
                if dataset in g:
                    setattr(snap, name, np.asarray(g[dataset][...]))
    return snap


def snapshot_time(filename):
    """Header/Time of a snapshot (without reading any particles)."""
    with h5py.File(filename, "r") as f:
        return float(_scalar(f["Header"].attrs.get("Time", 0.0)))


def snapshot_parameters(filename):
    """The run's parameters stored in a snapshot's Parameters group, as a dict
    'Section:key' -> str (empty when the file has none)."""
    out = {}
    with h5py.File(filename, "r") as f:
        if "Parameters" in f:
            for k, v in f["Parameters"].attrs.items():
                if isinstance(v, np.ndarray):
                    v = v.ravel()[0] if v.size else ""
                if isinstance(v, (bytes, np.bytes_)):
                    v = v.decode()
                out[k] = str(v)
    return out


def snapshot_files(directory, basename):
    """<directory>/<basename>_NNNN.hdf5, sorted by number."""
    pattern = re.compile(re.escape(basename) + r"_(\d+)\.hdf5$")
    found = []
    for path in glob.glob(os.path.join(directory, basename + "_*.hdf5")):
        m = pattern.search(os.path.basename(path))
        if m:
            found.append((int(m.group(1)), path))
    return [p for _, p in sorted(found)]


def final_snapshot(directory, basename):
    """The highest-numbered snapshot <basename>_NNNN.hdf5 in directory."""
    files = snapshot_files(directory, basename)
    if not files:
        raise FileNotFoundError(f"no {basename}_NNNN.hdf5 snapshot in {directory}")
    return files[-1]


def read_statistics(filename):
    """statistics.txt as a dict column name -> array.

    Lines starting with '#' are comments; the last comment line whose words include 'Step',
    'Time' and 'E_tot' names the columns (Step Time M_gas M_dm M_stars E_kin E_int E_pot E_tot
    p_x p_y p_z L_x L_y L_z in Kestrel's file)."""
    names = None
    rows = []
    with open(filename) as f:
        for line in f:
            s = line.strip()
            if not s:
                continue
            if s.startswith("#"):
                words = s.lstrip("#").split()
                if {"Step", "Time", "E_tot"} <= set(words):
                    names = words
                continue
            rows.append([float(w) for w in s.split()])
    if names is None:
        raise ValueError(f"{filename}: no column header line (# Step Time ... E_tot ...)")
    data = np.array(rows, dtype=np.float64).reshape(-1, len(names))
    return {n: data[:, i] for i, n in enumerate(names)}


def read_timesteps(filename):
    """timesteps.txt as a dict column name -> array (the '#' header line names the columns:
    step time dt min_bin max_bin updates wall_ms rebuild interactions)."""
    names, rows = None, []
    with open(filename) as f:
        for line in f:
            if line.startswith("#"):
                if names is None and line[1:].split():
                    names = line[1:].split()
                continue
            values = line.split()
            if names and len(values) == len(names):
                rows.append([float(v) for v in values])
    if names is None:
        raise ValueError(f"{filename}: no column header line (# step time dt ...)")
    data = np.array(rows, dtype=np.float64).reshape(-1, len(names))
    return {n: data[:, i] for i, n in enumerate(names)}


def read_task_times(filename):
    """task_times.txt as a dict kind -> thread-seconds (the lines `kind tasks seconds share`,
    the rebuilds and the rest included; '#' lines are the header)."""
    seconds = {}
    with open(filename) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            kind, _, sec, _ = line.split()
            seconds[kind] = float(sec)
    return seconds


def radial_offsets(coordinates, centre, box_size=None, dimension=3, periodic=True):
    """Offsets of particles from a centre (nearest periodic image when periodic), (N, dimension)."""
    d = np.asarray(coordinates, dtype=np.float64)[:, :dimension] - np.asarray(centre)[:dimension]
    if periodic and box_size is not None:
        L = np.asarray(box_size, dtype=np.float64)[:dimension]
        d -= L * np.round(d / L)
    return d
