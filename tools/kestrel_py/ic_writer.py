"""Write initial conditions in the SWIFT / GADGET-HDF5 layout.

The file holds one particle type (PartType0, gas).  Header attributes follow SWIFT's reader:
BoxSize (3 doubles), NumPart_ThisFile / NumPart_Total (7 x uint32, the high 32 bits in
NumPart_Total_HighWord), MassTable (7 zeros: masses are in the Masses dataset),
Flag_Entropy_ICs (zeros: InternalEnergy holds specific internal energies), NumFilesPerSnapshot,
Time, Redshift and Dimension.  A Units group carries the five cgs conversion factors.

The file is written under a temporary name in the same directory and renamed at the end, so a
crashed run never leaves a truncated file under the final name.
"""

import os

import h5py
import numpy as np

UNIT_KEYS = {
    "mass": "Unit mass in cgs (U_M)",
    "length": "Unit length in cgs (U_L)",
    "time": "Unit time in cgs (U_t)",
    "current": "Unit current in cgs (U_I)",
    "temperature": "Unit temperature in cgs (U_T)",
}


def _as_vectors(a, n, name):
    """An (n, 3) float64 array; 1D/2D input columns are padded with zeros."""
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 1:
        a = a[:, None]
    if a.shape[0] != n or a.ndim != 2 or not 1 <= a.shape[1] <= 3:
        raise ValueError(f"{name}: expected shape ({n}, 1..3), got {a.shape}")
    if a.shape[1] < 3:
        a = np.hstack([a, np.zeros((n, 3 - a.shape[1]))])
    return a


def _as_scalars(a, n, name):
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"{name}: expected shape ({n},), got {a.shape}")
    return a


def write_ic(filename, coordinates, velocities, masses, smoothing_lengths, internal_energies,
             box_size, dimension=3, ids=None, units=None, time=0.0):
    """Write a gas-only IC file.

    coordinates, velocities: (N, d) arrays, d <= 3 (missing components are written as 0).
    masses, smoothing_lengths, internal_energies: (N,) arrays or scalars.
    box_size: 3 lengths (a scalar is replicated; for 1D/2D pass e.g. [L, 1, 1]).
    ids: (N,) unsigned IDs, default 1..N.
    units: dict with any of the keys mass, length, time, current, temperature (cgs); 1 otherwise.
    Returns the file name.
    """
    coordinates = np.asarray(coordinates, dtype=np.float64)
    n = coordinates.shape[0]
    pos = _as_vectors(coordinates, n, "coordinates")
    vel = _as_vectors(velocities, n, "velocities")
    mass = _as_scalars(masses, n, "masses")
    h = _as_scalars(smoothing_lengths, n, "smoothing_lengths")
    u = _as_scalars(internal_energies, n, "internal_energies")
    if ids is None:
        ids = np.arange(1, n + 1, dtype=np.uint64)
    ids = np.asarray(ids, dtype=np.uint64)
    if ids.shape != (n,):
        raise ValueError(f"ids: expected shape ({n},), got {ids.shape}")
    box = np.broadcast_to(np.asarray(box_size, dtype=np.float64), (3,)).copy()
    if dimension not in (1, 2, 3):
        raise ValueError(f"dimension must be 1, 2 or 3, got {dimension}")
    for name, a in (("coordinates", pos), ("velocities", vel), ("masses", mass),
                    ("smoothing_lengths", h), ("internal_energies", u)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name}: non-finite values")
    if np.any(mass <= 0) or np.any(h <= 0) or np.any(u < 0):
        raise ValueError("masses and smoothing lengths must be > 0, internal energies >= 0")

    unit_values = {k: 1.0 for k in UNIT_KEYS}
    if units:
        unknown = set(units) - set(UNIT_KEYS)
        if unknown:
            raise ValueError(f"unknown unit keys {sorted(unknown)}")
        unit_values.update({k: float(v) for k, v in units.items()})

    return write_particle_file(filename, 0, {
        "Coordinates": pos, "Velocities": vel, "Masses": mass, "SmoothingLength": h,
        "InternalEnergy": u, "ParticleIDs": ids}, box, dimension, unit_values, time)


def write_particle_file(filename, part_type, datasets, box, dimension, unit_values, time):
    """Write one particle type's datasets (name -> array, in order) with the SWIFT/GADGET
    Header and Units groups; under a temporary name, renamed at the end. unit_values: the
    five UNIT_KEYS values in cgs. Returns the file name."""
    n = next(iter(datasets.values())).shape[0]
    counts = np.zeros(7, dtype=np.uint64)
    counts[part_type] = n
    low = (counts & np.uint64(0xFFFFFFFF)).astype(np.uint32)
    high = (counts >> np.uint64(32)).astype(np.uint32)

    directory, base = os.path.split(os.path.abspath(filename))
    tmp = os.path.join(directory, f".{base}.{os.getpid()}.tmp")
    try:
        with h5py.File(tmp, "w") as f:
            hd = f.create_group("Header")
            hd.attrs["BoxSize"] = box
            hd.attrs["NumPart_ThisFile"] = low
            hd.attrs["NumPart_Total"] = low
            hd.attrs["NumPart_Total_HighWord"] = high
            hd.attrs["MassTable"] = np.zeros(7, dtype=np.float64)
            hd.attrs["Flag_Entropy_ICs"] = np.zeros(7, dtype=np.uint32)
            hd.attrs["NumFilesPerSnapshot"] = np.int32(1)
            hd.attrs["Time"] = np.float64(time)
            hd.attrs["Redshift"] = np.float64(0.0)
            hd.attrs["Dimension"] = np.int32(dimension)
            ug = f.create_group("Units")
            for k, key in UNIT_KEYS.items():
                ug.attrs[key] = np.float64(unit_values[k])
            g = f.create_group(f"PartType{part_type}")
            for name, data in datasets.items():
                g.create_dataset(name, data=data)
        os.replace(tmp, filename)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return filename


def internal_energy(pressure, density, gamma):
    """Specific internal energy of an ideal gas: u = P / ((gamma - 1) rho)."""
    return np.asarray(pressure, dtype=np.float64) / ((gamma - 1.0) * np.asarray(density))


def smoothing_length(mass, density, dimension, eta=1.2348):
    """h = eta (m / rho)^(1/nu), the smoothing length for a mean inter-particle spacing."""
    return eta * (np.asarray(mass, dtype=np.float64) / np.asarray(density)) ** (1.0 / dimension)
