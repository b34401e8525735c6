#!/usr/bin/python3
"""Tests of tools/kestrel_py/gravity.py, evrard.py, sphere_scene.py and of the gravity scenes'
makeIC.py / analyse.py (PlummerSphere_3D, HernquistSphere_3D, ExternalPotentialOrbits,
EvrardCollapse_3D) on fake runs made here: the ICs evolved in python (leapfrog in the analytic
potential) and written as snapshots in Kestrel's layout, or snapshots built from the 1D Evrard
reference.

Run with Debian's python: /usr/bin/python3 tests/python/test_gravity_scenes.py  (exit status
non-zero on failure; about a minute).
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np
from scipy import integrate

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tools"))

from kestrel_py import evrard, fake_snapshot, gravity, sphere_scene  # noqa: E402
from kestrel_py import snapshot as snap  # noqa: E402

EXAMPLES = os.path.join(ROOT, "examples")
PYTHON = sys.executable or "/usr/bin/python3"


def run_script(*args, cwd=None):
    proc = subprocess.run([PYTHON, *args], cwd=cwd, capture_output=True, text=True,
                          env=dict(os.environ, MPLBACKEND="Agg", PYTHONDONTWRITEBYTECODE="1"))
    if proc.returncode != 0:
        raise AssertionError(f"{' '.join(args)} failed ({proc.returncode}):\n{proc.stdout}\n"
                             f"{proc.stderr}")
    return proc.stdout


def json_line(out):
    lines = [line for line in out.splitlines() if line.startswith("{")]
    assert len(lines) == 1, out
    return json.loads(lines[0])


# ---------------------------------------------------------------------------------------------


class Models(unittest.TestCase):
    def test_distribution_functions_give_the_density(self):
        """int 4 pi v^2 f(v^2/2 + Phi) dv = rho (and the Hernquist sigma_r^2, eq. 10)."""
        for model in (gravity.Plummer(), gravity.Hernquist()):
            for r in (0.01, 0.3, 1.0, 5.0, 30.0):
                psi = -float(model.potential(r))
                vmax = math.sqrt(2.0 * psi)

                def moment(k):
                    return integrate.quad(lambda v: 4.0 * math.pi * v ** (2 + k) *
                                          model.distribution_function(0.5 * v * v - psi),
                                          0.0, vmax, epsrel=1e-11, limit=200)[0]

                rho = moment(0)
                self.assertAlmostEqual(rho / float(model.density(r)), 1.0, delta=1e-8,
                                       msg=(model.name, r))
                if isinstance(model, gravity.Hernquist):
                    s2 = moment(2) / (3.0 * rho)
                    # (eq. 10 loses digits to cancellation at large r)
                    self.assertAlmostEqual(s2 / float(model.radial_velocity_dispersion(r)), 1.0,
                                           delta=1e-6)

    def test_mass_potential_and_density_agree(self):
        """M(<r) = int 4 pi r^2 rho, dPhi/dr = G M / r^2, numerical derivative of Phi."""
        for model in (gravity.Plummer(), gravity.Hernquist(),
                      gravity.NFW(1.0, 10.0, 1e-3, 0.0)):
            for r in (0.05, 0.5, 2.0, 10.0):
                if hasattr(model, "density"):
                    m = integrate.quad(lambda x: 4 * math.pi * x * x * float(model.density(x)),
                                       0.0, r)[0]
                    self.assertAlmostEqual(m / float(model.mass(r)), 1.0, delta=1e-8)
                self.assertAlmostEqual(float(model.dphi_dr(r)) * r * r / float(model.mass(r)),
                                       1.0, delta=1e-10)
        for model in (gravity.IsothermalSphere(1.0, 0.01), gravity.Hernquist(1, 1, 1, 0.01),
                      gravity.NFW(1.0, 10.0, 1e-3, 0.01), gravity.PointMass(2.0)):
            for r in (0.003, 0.05, 0.5, 2.0):
                h = 1e-6 * r
                num = (float(model.potential(r + h)) - float(model.potential(r - h))) / (2 * h)
                self.assertAlmostEqual(num / float(model.dphi_dr(r)), 1.0, delta=1e-7,
                                       msg=(model.name, r))

    def test_nfw_radii(self):
        nfw = gravity.NFW(1.0, 10.0, 1e-3)
        self.assertAlmostEqual(nfw.R200, (3.0 / (4 * math.pi * 200 * 1e-3)) ** (1 / 3), places=12)
        self.assertAlmostEqual(nfw.rs, nfw.R200 / 10.0, places=12)
        # mean density inside R_200 is 200 rho_crit
        self.assertAlmostEqual(float(nfw.mass(nfw.R200)) / (4 / 3 * math.pi * nfw.R200 ** 3),
                               0.2, places=10)

    def test_truncated_potential(self):
        model = gravity.Hernquist()
        t = gravity.Truncated(model, 10.0)
        r = np.array([0.5, 5.0, 10.0, 20.0])
        # continuous at r_t and Keplerian outside
        self.assertAlmostEqual(float(t.potential(10.0 - 1e-12)), float(t.potential(10.0 + 1e-12)),
                               places=9)
        self.assertAlmostEqual(float(t.potential(20.0)), -t.M / 20.0, places=14)
        # inside: the potential of the mass inside r_t only, by direct integration
        for x in r[:2]:
            direct = -t.M * 0 - float(model.mass(x)) / x - integrate.quad(
                lambda s: 4 * math.pi * s * float(model.density(s)), x, 10.0)[0]
            self.assertAlmostEqual(float(t.potential(x)), direct, places=9)


class Orbits(unittest.TestCase):
    def test_kepler_period(self):
        pm = gravity.PointMass(1.0)
        for E, L in ((-0.3, 0.8), (-0.45, 0.3), (-1.0, 0.7)):
            res = gravity.radial_period(pm, E, L)
            self.assertAlmostEqual(res["T_r"] / (2 * math.pi / (-2 * E) ** 1.5), 1.0, delta=1e-11)
            self.assertAlmostEqual(res["dphi"], 2 * math.pi, delta=1e-9)
            a, e = -1.0 / (2 * E), math.sqrt(1 + 2 * E * L * L)
            self.assertAlmostEqual(res["r_p"], a * (1 - e), delta=1e-12)
            self.assertAlmostEqual(res["r_a"], a * (1 + e), delta=1e-12)

    def test_isothermal_circular_limit(self):
        """Nearly circular orbits: T_r -> 2 pi / kappa, kappa^2 = 2 vrot^2 / r^2 (eps = 0)."""
        iso = gravity.IsothermalSphere(1.0, 0.0)
        r0 = 1.3
        v_a = gravity.apocentre_velocity(iso, r0 * 0.999, r0 * 1.001)
        E = 0.5 * v_a ** 2 + float(iso.potential(r0 * 1.001))
        res = gravity.radial_period(iso, E, r0 * 1.001 * v_a)
        self.assertAlmostEqual(res["T_r"] / (2 * math.pi * r0 / math.sqrt(2.0)), 1.0, delta=1e-5)
        self.assertAlmostEqual(res["dphi"], 2 * math.pi / math.sqrt(2.0), delta=1e-4)

    def test_period_and_precession_against_a_fine_leapfrog(self):
        """The analytic T_r and the pericentre finder against orbits integrated with 20000
        leapfrog steps per period, sampled 3 and 17.3 times per period."""
        cases = [(gravity.PointMass(), 0.2, 2.0), (gravity.IsothermalSphere(1.0, 0.01), 0.2, 2.0),
                 (gravity.Hernquist(1, 1, 1, 0.01), 0.5, 2.0),
                 (gravity.NFW(1.0, 10.0, 1e-3, 0.01), 0.05, 0.5)]
        for pot, r_p, r_a in cases:
            v_a = gravity.apocentre_velocity(pot, r_p, r_a)
            E = 0.5 * v_a * v_a + float(pot.potential(r_a))
            res = gravity.radial_period(pot, E, r_a * v_a)
            self.assertAlmostEqual(res["r_p"], r_p, delta=1e-10)
            T = res["T_r"]
            t, x, v = gravity.leapfrog(pot, [[r_a, 0, 0]], [[0, v_a, 0]], T / 20000, 20000 * 6)
            for per in (3.0, 17.3):
                k = int(20000 / per)
                tp, dirs = gravity.pericentres_from_samples(pot, t[::k], x[::k, 0], v[::k, 0])
                self.assertGreaterEqual(tp.size, 5)
                self.assertAlmostEqual((tp[-1] - tp[0]) / (tp.size - 1) / T, 1.0, delta=1e-7,
                                       msg=pot.name)
                prec = gravity.apsidal_precession(dirs, [0, 0, 1])
                self.assertAlmostEqual(float(np.mean(prec)),
                                       gravity.wrap_angle(res["dphi"] - 2 * math.pi), delta=2e-5,
                                       msg=pot.name)

    def test_external_potential_from_a_section(self):
        p = gravity.external_potential("nfw", {"useabspos": 0, "position": [1.0, 0.0, 0.0],
                                               "M_200": 2.0, "concentration": 5.0,
                                               "critical_density": 1e-2, "epsilon": 0.1},
                                       box_size=[10.0, 10.0, 10.0])
        self.assertEqual(tuple(p.centre), (6.0, 5.0, 5.0))
        self.assertEqual((p.M200, p.c, p.rho_crit, p.eps), (2.0, 5.0, 1e-2, 0.1))
        h = gravity.external_potential("hernquist", {"mass": 3.0, "scalelength": 2.0,
                                                     "epsilon": 0.0, "position": [1, 2, 3]})
        self.assertAlmostEqual(float(h.potential(1.0)), -3.0 / 3.0)
        self.assertEqual(tuple(h.centre), (1.0, 2.0, 3.0))


class Samplers(unittest.TestCase):
    def check(self, name, n=40000):
        m = sphere_scene.model(name)
        pos, vel, mass = m.sample(n, 7)
        self.assertAlmostEqual(float(mass.sum()), m.truncated_mass_fraction(), places=12)
        self.assertLess(np.max(np.abs(pos.mean(axis=0))), 1e-12)
        self.assertLess(np.max(np.abs(vel.mean(axis=0))), 1e-12)
        r = np.sqrt(np.sum(pos ** 2, axis=1))
        # all bound, all within the truncation (less the centre-of-mass shift)
        e = 0.5 * np.sum(vel ** 2, axis=1) + m.potential.potential(r)
        self.assertTrue(np.all(e < 0))
        self.assertLess(r.max(), 1.01 * m.truncation_radius())
        radii = gravity.lagrangian_radii(pos, mass, np.zeros(3))
        exact = m.exact_lagrangian_radii(mass.sum())
        np.testing.assert_allclose(radii, exact, rtol=0.03)
        # virial ratio: all particles in the truncated model's potential, and direct summation
        k = gravity.kinetic_energy(vel, mass)
        w = 0.5 * np.sum(mass * gravity.truncated_potential(m.potential, r,
                                                            m.truncation_radius()))
        self.assertAlmostEqual(2 * k / abs(w), 1.0, delta=0.01)
        q, _, _ = gravity.virial_ratio_direct(pos, vel, mass, n_sample=4000, seed=3)
        self.assertAlmostEqual(q, 1.0, delta=0.05)
        # binned density against the model
        rc, rho, counts = sphere_scene.density_profile(
            pos, mass, np.zeros(3), *m.exact_lagrangian_radii(mass.sum(), (0.01, 0.99)))
        ok = counts >= 200
        np.testing.assert_allclose(rho[ok] / m.potential.density(rc[ok]), 1.0, atol=0.1)
        # isotropy: sigma_r^2 = sigma_t^2 / 2
        vr = np.sum(pos * vel, axis=1) / r
        vt2 = np.sum(vel ** 2, axis=1) - vr ** 2
        self.assertAlmostEqual(np.mean(vt2) / (2 * np.mean(vr ** 2)), 1.0, delta=0.03)
        return pos, vel, mass, m

    def test_plummer(self):
        pos, vel, mass, m = self.check("plummer")
        # the speed distribution of the model: <v^2> = -W / M... 2 K = |W| checked above;
        # Aarseth et al.: q = v / v_esc has mean 0.5 ... check <q> = int q g / int g
        r = np.sqrt(np.sum(pos ** 2, axis=1))
        qv = np.sqrt(np.sum(vel ** 2, axis=1)) / np.sqrt(2.0 / np.sqrt(r * r + 1.0))
        g = integrate.quad(lambda q: q * q * (1 - q * q) ** 3.5, 0, 1)[0]
        gq = integrate.quad(lambda q: q ** 3 * (1 - q * q) ** 3.5, 0, 1)[0]
        self.assertAlmostEqual(float(np.mean(qv)), gq / g, delta=0.01)

    def test_hernquist(self):
        pos, vel, mass, m = self.check("hernquist")
        # velocity dispersion profile against Hernquist's eq. 10, in radial bins
        r = np.sqrt(np.sum(pos ** 2, axis=1))
        vr = np.sum(pos * vel, axis=1) / r
        for lo, hi in ((0.1, 0.3), (0.5, 1.0), (2.0, 5.0)):
            sel = (r >= lo) & (r < hi)
            rm = np.sqrt(lo * hi)
            self.assertAlmostEqual(np.mean(vr[sel] ** 2) /
                                   float(m.potential.radial_velocity_dispersion(rm)), 1.0,
                                   delta=0.06, msg=(lo, hi))


class Readers(unittest.TestCase):
    def test_collisionless_ic_and_part_type_reader(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "ic.hdf5")
            pos = np.random.default_rng(1).uniform(1, 9, (10, 3))
            gravity.write_collisionless_ic(path, pos, np.ones((10, 3)), 0.1, [10.0] * 3)
            s = snap.read_snapshot(path, part_type=1)
            self.assertEqual(s.count, 10)
            np.testing.assert_array_equal(s.coordinates, pos)
            np.testing.assert_array_equal(s.ids, np.arange(1, 11))
            self.assertEqual(s.part_type, 1)
            self.assertEqual(snap.read_snapshot(path).count, 0)    # no gas
            with self.assertRaises(ValueError):
                gravity.write_collisionless_ic(path, pos + 5.0, pos, 1.0, [10.0] * 3)
            # fake snapshot with gas and dark matter, parameters, statistics
            fake = os.path.join(tmp, "fake_0003.hdf5")
            fake_snapshot.write_fake_particles(
                fake, 1.5, [10.0] * 3,
                {0: {"Coordinates": pos[:4], "Masses": 1.0, "Densities": 2.0,
                     "InternalEnergies": 3.0, "Potentials": -np.arange(4.0)},
                 1: {"Coordinates": pos, "Velocities": pos, "Masses": 0.5,
                     "Accelerations": -pos}},
                parameters={"Physics:external_potential": "nfw", "NFWPotential:position":
                            "[1, 2, 3]"}, gamma=5.0 / 3.0)
            g = snap.read_snapshot(fake)
            self.assertEqual((g.count, g.time), (4, 1.5))
            np.testing.assert_array_equal(g.potentials, -np.arange(4.0))
            d = snap.read_snapshot(fake, part_type=1)
            np.testing.assert_array_equal(d.ids, np.arange(5, 15))
            np.testing.assert_array_equal(d.accelerations, -pos)
            self.assertIsNone(d.potentials)
            with self.assertRaises(KeyError) as err:
                d.require("potentials")
            self.assertIn("PartType1/Potentials", str(err.exception))
            self.assertEqual(snap.snapshot_time(fake), 1.5)
            params = snap.snapshot_parameters(fake)
            self.assertEqual(params["NFWPotential:position"], "[1, 2, 3]")
            self.assertEqual(params["InitialConditions:periodic"], "0")
            st = os.path.join(tmp, "statistics.txt")
            fake_snapshot.write_fake_statistics(st, [0.0, 1.0], E_kin=[1.0, 2.0], E_pot=-3.0)
            stats = snap.read_statistics(st)
            np.testing.assert_array_equal(stats["E_tot"], [-2.0, -1.0])
            np.testing.assert_array_equal(stats["Step"], [0.0, 1.0])


# ---------------------------------------------------------------------------------------------
# The scenes on fake runs


def fake_sphere_run(scene, name, folder, n, t_end, n_snapshots, dt=0.01, ic_args=()):
    """makeIC.py --n n, then the particles evolved with a leapfrog in the truncated model's
    (fixed) potential; snapshots with Potentials and Accelerations, statistics.txt."""
    ic = os.path.join(folder, f"{name}.hdf5")
    out = run_script(os.path.join(EXAMPLES, scene, "makeIC.py"), "--n", str(n), "-o", ic,
                     "--t-end", str(t_end), *ic_args)
    s = snap.read_snapshot(ic, part_type=1)
    m = sphere_scene.model(name)
    pot = gravity.Truncated(m.potential, m.truncation_radius())
    # the fixed potential is centred where the analysis measures from by default: the centre of
    # mass (the box centre) for Plummer, the density centre for Hernquist (its centre of mass
    # is ~ 8 a / sqrt(N) from the cusp)
    centre = (gravity.shrinking_sphere_centre(s.coordinates, s.masses)
              if m.centre_method == "density" else 0.5 * s.box_size)
    steps = int(round(t_end / n_snapshots / dt))
    t, x, v = gravity.leapfrog(pot, s.coordinates - centre, s.velocities, t_end / n_snapshots /
                               steps, steps * n_snapshots, steps)
    # E_pot as a self-gravitating run writes it, 1/2 sum m phi: in this fixed potential
    # E_kin + E_pot is then conserved only up to the fluctuations of E_kin / 2
    stats_t, ekin, epot = [], [], []
    for i in range(t.size):
        r = np.sqrt(np.sum(x[i] ** 2, axis=1))
        phi = pot.potential(r)
        fake_snapshot.write_fake_particles(
            os.path.join(folder, f"{name}_{i:04d}.hdf5"), t[i], s.box_size,
            {1: {"Coordinates": x[i] + centre, "Velocities": v[i], "Masses": s.masses,
                 "ParticleIDs": s.ids, "Potentials": phi, "Accelerations": pot.acceleration(x[i])}})
        stats_t.append(t[i])
        ekin.append(0.5 * np.sum(s.masses * np.sum(v[i] ** 2, axis=1)))
        epot.append(0.5 * np.sum(s.masses * phi))
    fake_snapshot.write_fake_statistics(os.path.join(folder, "statistics.txt"), stats_t,
                                        M_dm=s.masses.sum(), E_kin=ekin, E_pot=epot)
    return out


class SphereScenes(unittest.TestCase):
    def run_scene(self, scene, name, t_end):
        with tempfile.TemporaryDirectory() as tmp:
            out = fake_sphere_run(scene, name, tmp, 3000, t_end, 10)
            self.assertIn("2K/|W|", out)
            last = os.path.join(tmp, f"{name}_0010.hdf5")
            res = json_line(run_script(os.path.join(EXAMPLES, scene, "analyse.py"), last,
                                       "--output-dir", tmp))
            self.assertTrue(os.path.exists(os.path.join(tmp, f"{name}.png")))
            self.assertTrue(os.path.exists(os.path.join(tmp, f"{name}_norms.json")))
            self.assertEqual(res["n_snapshots"], 11)
            self.assertEqual(res["n_particles"], 3000)
            self.assertAlmostEqual(res["time"], t_end, places=9)
            self.assertAlmostEqual(res["time_in_t_dyn"], t_end / res["t_dyn"], places=9)
            # in the model's own potential the sphere stays in equilibrium: only sampling noise
            self.assertLess(res["lagrangian_max_drift"], 0.08)
            self.assertLess(res["density_rel_error_final"], 0.25)
            self.assertLess(abs(res["energy_change"]), 0.01)
            self.assertAlmostEqual(res["virial_ratio_initial"], 1.0, delta=0.05)
            self.assertAlmostEqual(res["virial_ratio_final"], 1.0, delta=0.05)
            self.assertLess(res["potential_rel_l1"], 1e-12)
            self.assertLess(res["acceleration_rel_l1"], 1e-12)
            self.assertLess(res["centre_drift"], 0.2)
            self.assertEqual(res["mass_change"], 0.0)
            for k in (10, 50, 90):
                self.assertLess(abs(res[f"r{k}_initial_error"]), 0.06)
            # the other --centre, and --no-plot
            other = "com" if res["centre_method"] == "density" else "density"
            res2 = json_line(run_script(os.path.join(EXAMPLES, scene, "analyse.py"), last,
                                        "--centre", other, "--no-plot", "--output-dir", tmp))
            self.assertEqual(res2["centre_method"], other)
            self.assertLess(res2["lagrangian_max_drift"], 0.1)
            # an earlier snapshot: only the series up to it
            res3 = json_line(run_script(os.path.join(EXAMPLES, scene, "analyse.py"),
                                        os.path.join(tmp, f"{name}_0004.hdf5"), "--no-plot",
                                        "--output-dir", tmp))
            self.assertEqual(res3["n_snapshots"], 5)

    def test_plummer(self):
        self.run_scene("PlummerSphere_3D", "plummer", 21.08)

    def test_hernquist(self):
        self.run_scene("HernquistSphere_3D", "hernquist", 53.05)

    def test_direct_check_of_the_field_errors(self):
        """--direct-check: potentials and accelerations by direct summation against the model
        (the noise floor of a perfect solver on this particle set)."""
        with tempfile.TemporaryDirectory() as tmp:
            out = run_script(os.path.join(EXAMPLES, "PlummerSphere_3D", "makeIC.py"), "--n",
                             "20000", "--direct-check", "300", "-o",
                             os.path.join(tmp, "p.hdf5"))
            self.assertIn("direct summation over all particles", out)


def fake_orbit_run(name, folder, steps_per_snapshot=100, with_parameters=True):
    sys.path.insert(0, os.path.join(EXAMPLES, "ExternalPotentialOrbits"))
    import makeIC  # noqa: E402 (the scene's makeIC module: parameters and potentials)
    sys.path.pop(0)
    params = makeIC.load_parameters(name)
    pot = makeIC.potential_from_parameters(params)
    s = snap.read_snapshot(os.path.join(folder, f"{name}.hdf5"), part_type=1)
    t_end = params["TimeIntegration"]["time_end"]
    n_snap = int(round(t_end / params["Snapshots"]["delta_time"]))
    dt = t_end / n_snap / steps_per_snapshot
    t, x, v = gravity.leapfrog(pot, s.coordinates - pot.centre, s.velocities, dt,
                               n_snap * steps_per_snapshot, steps_per_snapshot)
    flat = None
    if with_parameters:   # as Kestrel writes them: every value as its YAML text
        flat = {}
        for section, values in params.items():
            for key, value in values.items():
                flat[f"{section}:{key}"] = (f"[{', '.join(str(c) for c in value)}]"
                                            if isinstance(value, list) else str(value))
    order = np.random.default_rng(0).permutation(s.count)   # snapshots need not keep the order
    for i in range(t.size):
        r = np.sqrt(np.sum(x[i] ** 2, axis=1))
        o = order if i % 2 else np.arange(s.count)
        fake_snapshot.write_fake_particles(
            os.path.join(folder, f"{name}_{i:04d}.hdf5"), t[i], s.box_size,
            {1: {"Coordinates": (x[i] + pot.centre)[o], "Velocities": v[i][o],
                 "Masses": s.masses[o], "ParticleIDs": s.ids[o],
                 "Potentials": pot.potential(r)[o],
                 "Accelerations": pot.acceleration(x[i])[o]}}, parameters=flat)


class OrbitScene(unittest.TestCase):
    def test_orbits(self):
        scene = os.path.join(EXAMPLES, "ExternalPotentialOrbits")
        with tempfile.TemporaryDirectory() as tmp:
            out = run_script(os.path.join(scene, "makeIC.py"), cwd=tmp)
            self.assertIn("T_r = 7.248846", out)
            for name in ("point_mass", "isothermal_sphere", "hernquist", "nfw"):
                fake_orbit_run(name, tmp, with_parameters=(name != "hernquist"))
            # one potential, by snapshot (as tests/scenes/run_scene.py calls it)
            res = json_line(run_script(os.path.join(scene, "analyse.py"),
                                       os.path.join(tmp, "nfw_0200.hdf5"), "--output-dir", tmp))
            self.assertEqual(res["potential"], "nfw")
            self.assertEqual(res["n_snapshots"], 201)
            self.assertEqual(res["n_particles"], 3)
            self.assertGreaterEqual(res["pericentres_min"], 7)
            self.assertLess(res["energy_max_change"], 1e-4)
            self.assertLess(res["angular_momentum_max_change"], 1e-12)
            self.assertLess(res["period_max_error"], 1e-6)
            self.assertLess(res["precession_max_error"], 1e-5)
            self.assertLess(res["potential_formula_error"], 1e-12)
            self.assertLess(res["acceleration_formula_error"], 1e-12)
            self.assertTrue(os.path.exists(os.path.join(tmp, "orbits_nfw.png")))
            # the hernquist snapshots have no Parameters: the potential comes from the YAML
            res = json_line(run_script(os.path.join(scene, "analyse.py"), "hernquist",
                                       "--run-dir", tmp, "--no-plot"))
            self.assertEqual(res["potential"], "hernquist")
            np.testing.assert_allclose(res["T_r_exact"], [10.839080, 11.969256, 14.483817],
                                       rtol=1e-6)
            # all of them
            res = json_line(run_script(os.path.join(scene, "analyse.py"), "all", "--run-dir",
                                       tmp, "--no-plot"))
            self.assertEqual(res["potentials"], ["point_mass", "isothermal_sphere", "hernquist",
                                                 "nfw"])
            self.assertLess(res["period_max_error"], 1e-5)
            self.assertLess(res["energy_max_change"], 1e-3)
            self.assertIn("point_mass_precession_max_error", res)
            self.assertTrue(os.path.exists(os.path.join(tmp, "orbits_norms.json")))


class Evrard(unittest.TestCase):
    def test_initial_conditions(self):
        with tempfile.TemporaryDirectory() as tmp:
            ic = os.path.join(tmp, "evrard.hdf5")
            out = run_script(os.path.join(EXAMPLES, "EvrardCollapse_3D", "makeIC.py"), "--n",
                             "24", "-o", ic)
            self.assertIn("gas particles", out)
            s = snap.read_snapshot(ic)
            import h5py
            with h5py.File(ic) as f:
                h = f["PartType0/SmoothingLength"][...]
                u = f["PartType0/InternalEnergy"][...]
            np.testing.assert_allclose(u, 0.05)
            self.assertAlmostEqual(float(s.masses.sum()), 1.0, places=12)
            d = s.coordinates - 5.0
            r = np.sqrt(np.sum(d * d, axis=1))
            self.assertLess(r.max(), 1.0)
            self.assertGreater(r.min(), 0.0)
            # M(<r) = r^2: Lagrangian radii sqrt(f)
            radii = gravity.lagrangian_radii(s.coordinates, s.masses, [5.0] * 3,
                                             (0.1, 0.3, 0.5, 0.7, 0.9))
            np.testing.assert_allclose(radii, np.sqrt([0.1, 0.3, 0.5, 0.7, 0.9]), rtol=0.04)
            # M(<r) = r^2 at every particle (binned densities scatter: the stretched lattice
            # keeps its layers)
            order = np.argsort(r)
            m_enc = np.cumsum(s.masses[order])
            self.assertLess(np.max(np.abs(m_enc - r[order] ** 2)), 0.03)   # ~ 0.6 / n
            np.testing.assert_allclose(h, 1.2348 * (s.masses * 2 * math.pi * r) ** (1 / 3))

    def test_reference_solver(self):
        """Total energy conserved to round-off; the initial energies; the solution converges
        (400 against 800 shells) towards the committed 2000-shell reference."""
        a = evrard.solve(1.2, 400, (0.8,))
        b = evrard.solve(1.2, 800, (0.8,))
        for s in (a, b):
            e = s.E_tot
            self.assertLess(np.max(np.abs(e - e[0])), 1e-9)
            self.assertAlmostEqual(s.E_int[0], 0.05, places=12)
            self.assertAlmostEqual(s.E_pot[0], -2.0 / 3.0, delta=2e-3)  # nodal W, O(1/N)
        prof, ener = evrard.read_reference(os.path.join(EXAMPLES, "EvrardCollapse_3D",
                                                        "evrard_reference.txt"))
        self.assertEqual(prof["t"], 0.8)
        e_ref = np.interp(b.times, ener["t"], ener["E_int"])
        e_a = np.interp(b.times, a.times, a.E_int)
        self.assertLess(np.max(np.abs(b.E_int - e_ref)), np.max(np.abs(e_a - e_ref)))
        self.assertLess(np.max(np.abs(b.E_int - e_ref)), 0.03)
        i = np.argmax(ener["E_int"])
        self.assertTrue(1.0 < ener["t"][i] < 1.15)

    def test_analysis_on_a_snapshot_built_from_the_reference(self):
        """Particles of the ICs moved to the reference's radius of their enclosed mass at
        t = 0.8, with its density, velocity and pressure; statistics.txt from the reference's
        energies: the norms must be small and the energy landmarks those of the reference."""
        scene = os.path.join(EXAMPLES, "EvrardCollapse_3D")
        prof, ener = evrard.read_reference(os.path.join(scene, "evrard_reference.txt"))
        with tempfile.TemporaryDirectory() as tmp:
            ic = os.path.join(tmp, "evrard.hdf5")
            run_script(os.path.join(scene, "makeIC.py"), "--n", "24", "-o", ic)
            s = snap.read_snapshot(ic)
            d = s.coordinates - 5.0
            r0 = np.sqrt(np.sum(d * d, axis=1))
            order = np.argsort(r0)
            m_enc = np.empty(s.count)
            m_enc[order] = (np.arange(s.count) + 0.5) * s.masses[0]
            # shell centres are at the mass coordinate between the interfaces
            m_mid = np.concatenate([[0.0], prof["m"]])
            m_mid = 0.5 * (m_mid[1:] + m_mid[:-1])
            r1 = np.interp(m_enc, m_mid, prof["r"])
            rho = np.interp(m_enc, m_mid, prof["rho"])
            v = np.interp(m_enc, m_mid, prof["v"])
            p = np.interp(m_enc, m_mid, prof["P"])
            rhat = d / r0[:, None]
            for i, (t, pos, vel) in enumerate(((0.0, d, 0.0 * d),
                                               (0.8, rhat * r1[:, None], rhat * v[:, None]),
                                               (1.6, rhat * r1[:, None], rhat * v[:, None]))):
                fake_snapshot.write_fake_snapshot(
                    os.path.join(tmp, f"evrard_{i:04d}.hdf5"), t, [10.0] * 3, 3, pos + 5.0,
                    vel, s.masses, rho if i else 1.0, p if i else 1.0, 5.0 / 3.0, periodic=False)
            fake_snapshot.write_fake_statistics(
                os.path.join(tmp, "statistics.txt"), ener["t"], M_gas=1.0, E_kin=ener["E_kin"],
                E_int=ener["E_int"], E_pot=ener["E_pot"])
            res = json_line(run_script(os.path.join(scene, "analyse.py"),
                                       os.path.join(tmp, "evrard_0002.hdf5"), "--output-dir",
                                       tmp))
            self.assertTrue(os.path.exists(os.path.join(tmp, "evrard.png")))
            self.assertTrue(os.path.exists(os.path.join(tmp, "evrard_energy.png")))
            self.assertEqual(res["profile_time"], 0.8)
            self.assertEqual(res["time"], 1.6)
            self.assertTrue(res["reference"])
            self.assertLess(res["L1_log_rho"], 0.02)
            self.assertLess(res["L1_v"], 0.02)
            self.assertLess(res["L1_log_A"], 0.02)
            self.assertLess(abs(res["energy_change"]), 1e-8)
            for key in ("L1_E_kin", "L1_E_int", "L1_E_pot"):
                self.assertLess(res[key], 1e-6)
            self.assertEqual(res["time_max_E_int"], res["time_max_E_int_reference"])
            self.assertAlmostEqual(res["virial_ratio_final"],
                                   (2 * ener["E_kin"][-1] + 2 * ener["E_int"][-1]) /
                                   abs(ener["E_pot"][-1]), places=6)
            self.assertAlmostEqual(res["virial_ratio_final"], res["virial_ratio_final_reference"],
                                   places=6)


if __name__ == "__main__":
    unittest.main()
