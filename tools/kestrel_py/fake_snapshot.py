"""Write a minimal snapshot in SWIFT's layout (for testing analysis scripts without a run).

Holds Header (BoxSize, Time, Dimension, NumPart_*), HydroScheme ("Adiabatic index"),
Parameters ("InitialConditions:periodic") and PartType0 with Coordinates, Velocities, Masses,
Densities, Pressures, InternalEnergies, SmoothingLengths and ParticleIDs.

`write_fake_particles` writes any particle types (e.g. PartType1 dark matter with Potentials and
Accelerations, as Kestrel writes them with gravity on), and optionally run parameters in the
Parameters group ("Section:key" attributes holding strings, as Kestrel writes them).
"""

import h5py
import numpy as np

from .lattices import pad3


def _header_attributes(hd, counts, box_size, time, dimension):
    """The Header group's attributes of a one-file snapshot with `counts` particles per type."""
    hd.attrs["BoxSize"] = np.broadcast_to(np.asarray(box_size, dtype=np.float64), (3,))
    hd.attrs["Time"] = np.array([time], dtype=np.float64)
    hd.attrs["Dimension"] = np.array([dimension], dtype=np.int32)
    hd.attrs["NumPart_ThisFile"] = counts
    hd.attrs["NumPart_Total"] = counts
    hd.attrs["NumPart_Total_HighWord"] = np.zeros(7, dtype=np.uint32)
    hd.attrs["MassTable"] = np.zeros(7)
    hd.attrs["NumFilesPerSnapshot"] = np.array([1], dtype=np.int32)
    hd.attrs["Redshift"] = np.array([0.0])


def write_fake_snapshot(filename, time, box_size, dimension, coordinates, velocities, masses,
                        densities, pressures, gamma, smoothing_lengths=None, periodic=True):
    pos = pad3(coordinates)
    vel = pad3(velocities)
    n = pos.shape[0]
    rho = np.broadcast_to(np.asarray(densities, dtype=np.float64), (n,))
    p = np.broadcast_to(np.asarray(pressures, dtype=np.float64), (n,))
    m = np.broadcast_to(np.asarray(masses, dtype=np.float64), (n,))
    h = (np.broadcast_to(np.asarray(smoothing_lengths, dtype=np.float64), (n,))
         if smoothing_lengths is not None else 1.2348 * (m / rho) ** (1.0 / dimension))
    with h5py.File(filename, "w") as f:
        hd = f.create_group("Header")
        counts = np.zeros(7, dtype=np.uint32)
        counts[0] = n
        _header_attributes(hd, counts, box_size, time, dimension)
        f.create_group("HydroScheme").attrs["Adiabatic index"] = np.array([gamma])
        f.create_group("Parameters").attrs["InitialConditions:periodic"] = np.bytes_(
            "1" if periodic else "0")
        g = f.create_group("PartType0")
        g["Coordinates"] = pos
        g["Velocities"] = vel
        g["Masses"] = m
        g["Densities"] = rho
        g["Pressures"] = p
        g["InternalEnergies"] = p / ((gamma - 1.0) * rho)
        g["SmoothingLengths"] = h
        g["ParticleIDs"] = np.arange(1, n + 1, dtype=np.uint64)
    return filename


def write_fake_particles(filename, time, box_size, groups, dimension=3, periodic=False,
                         gamma=None, parameters=None):
    """A snapshot holding the given particle groups.

    groups: {part_type: {dataset name: array}}; every group needs Coordinates (N, 3); its
    ParticleIDs default to consecutive numbers (continuing across the groups).
    parameters: {"Section:key": value} written as strings to the Parameters group (the
    InitialConditions:periodic entry is always written).  gamma, when given, goes to
    HydroScheme "Adiabatic index"."""
    counts = np.zeros(7, dtype=np.uint32)
    params = {"InitialConditions:periodic": "1" if periodic else "0"}
    params.update({str(k): str(v) for k, v in (parameters or {}).items()})
    with h5py.File(filename, "w") as f:
        hd = f.create_group("Header")
        next_id = 1
        for t, fields in sorted(groups.items()):
            pos = pad3(fields["Coordinates"])
            n = pos.shape[0]
            counts[int(t)] = n
            g = f.create_group(f"PartType{int(t)}")
            g["Coordinates"] = pos
            for name, data in fields.items():
                if name == "Coordinates":
                    continue
                a = np.asarray(data)
                if a.ndim == 0:
                    a = np.full(n, a, dtype=np.float64)
                g[name] = a
            if "ParticleIDs" not in fields:
                g["ParticleIDs"] = np.arange(next_id, next_id + n, dtype=np.uint64)
            next_id += n
        _header_attributes(hd, counts, box_size, time, dimension)
        if gamma is not None:
            f.create_group("HydroScheme").attrs["Adiabatic index"] = np.array([gamma])
        pg = f.create_group("Parameters")
        for k, v in params.items():
            pg.attrs[k] = np.bytes_(v)
    return filename


STATISTICS_COLUMNS = ["Step", "Time", "M_gas", "M_dm", "M_stars", "E_kin", "E_int", "E_pot",
                      "E_tot", "p_x", "p_y", "p_z", "L_x", "L_y", "L_z"]


def write_fake_statistics(filename, time, **columns):
    """A statistics.txt in Kestrel's layout (io/run_logs.cpp): the columns of
    STATISTICS_COLUMNS, one row per entry of `time`; columns not given are 0, except Step
    (0, 1, 2, ...) and E_tot (E_kin + E_int + E_pot)."""
    t = np.asarray(time, dtype=np.float64)
    data = {"Step": np.arange(t.size, dtype=np.float64), "Time": t}
    for name in STATISTICS_COLUMNS[2:]:
        data[name] = np.broadcast_to(np.asarray(columns.pop(name, 0.0), dtype=np.float64),
                                     t.shape)
    if columns:
        raise ValueError(f"unknown statistics columns {sorted(columns)}")
    data["E_tot"] = data["E_kin"] + data["E_int"] + data["E_pot"]
    with open(filename, "w") as f:
        f.write("# Kestrel statistics: totals over all particles, internal units (fake).\n")
        f.write("#" + " ".join(f"{c:>16s}" for c in STATISTICS_COLUMNS) + "\n")
        for i in range(t.size):
            f.write(" " + " ".join(f"{data[c][i]:16.9e}" for c in STATISTICS_COLUMNS) + "\n")
    return filename
