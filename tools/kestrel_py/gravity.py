"""Gravity pieces shared by the self-gravity and external-potential scenes.

Analytic models (potential Phi(r), dPhi/dr, enclosed mass M(<r), density rho(r)):
  Plummer (1911)          Phi = -G M / sqrt(r^2 + a^2)
  Hernquist (1990)        Phi = -G M / (sqrt(r^2 + eps^2) + a)       (eps = 0: Hernquist's eq. 5)
  point mass              Phi = -G M / r
  isothermal sphere       Phi = vrot^2 ln(sqrt(r^2 + eps^2))
  NFW (Navarro, Frenk & White 1996)
                          Phi = -G M_200 / f(c) ln(1 + r_e / r_s) / r_e,
                          r_e = sqrt(r^2 + eps^2), f(c) = ln(1 + c) - c / (1 + c),
                          R_200 = (3 M_200 / (4 pi 200 rho_crit))^(1/3), r_s = R_200 / c
The softened forms are the ones Kestrel's external potentials use (the YAML sections
PointMassPotential, IsothermalPotential, HernquistPotential, NFWPotential, SWIFT's names);
`external_potential(name, section)` builds one from such a section.

Orbits: `radial_period(potential, E, L)` gives the peri- and apocentre and the radial period
T_r = 2 int_{r_p}^{r_a} dr / sqrt(2 (E - Phi(r)) - L^2 / r^2) (Binney & Tremaine 2008, eq. 3.17)
and the azimuthal advance per radial period (eq. 3.18b), with the endpoint singularities removed
by the substitution r = r_m + (r_a - r_p) / 2 sin(theta).

Samplers: `sample_plummer` (Aarseth, Henon & Wielen 1974: radius from the inverted cumulative
mass, speed by von Neumann rejection of q^2 (1 - q^2)^(7/2), q = v / v_esc) and
`sample_hernquist` (radius from the inverted M(<r); speed by rejection against the isotropic
distribution function f(E) of Hernquist 1990, eq. 17).  Both are truncated at a radius (see the
functions) and have their centre of mass and mean velocity removed.

Also: Lagrangian radii, the shrinking-sphere density centre (Power et al. 2003), the direct-sum
potential energy, and `write_collisionless_ic` (PartType1/PartType4 ICs in SWIFT's layout).
"""

import math
import warnings

import numpy as np
from scipy import integrate, optimize

# ---------------------------------------------------------------------------------------------
# Analytic models


class Potential:
    """A spherical potential about `centre`: potential(r), dphi_dr(r) (> 0 for attraction),
    and, where defined, mass(r) (enclosed) and density(r)."""

    name = "potential"
    centre = (0.0, 0.0, 0.0)

    def potential(self, r):
        raise NotImplementedError

    def dphi_dr(self, r):
        raise NotImplementedError

    def circular_velocity(self, r):
        r = np.asarray(r, dtype=np.float64)
        return np.sqrt(r * self.dphi_dr(r))

    def acceleration(self, x):
        """-grad Phi at positions x (N, 3), relative to the centre already subtracted."""
        x = np.atleast_2d(np.asarray(x, dtype=np.float64))
        r = np.sqrt(np.sum(x * x, axis=1))
        with np.errstate(invalid="ignore", divide="ignore"):
            g = np.where(r > 0, self.dphi_dr(r) / r, 0.0)
        return -g[:, None] * x

    def specific_energy(self, x, v):
        """1/2 v^2 + Phi(|x|) for offsets x (N, 3) from the centre and velocities v (N, 3)."""
        x = np.atleast_2d(x)
        v = np.atleast_2d(v)
        return 0.5 * np.sum(v * v, axis=1) + self.potential(np.sqrt(np.sum(x * x, axis=1)))


class Plummer(Potential):
    """Plummer (1911) sphere: rho = 3 M / (4 pi a^3) (1 + r^2/a^2)^(-5/2)."""

    name = "plummer"

    def __init__(self, mass=1.0, scale=1.0, G=1.0, centre=(0.0, 0.0, 0.0)):
        self.M, self.a, self.G, self.centre = float(mass), float(scale), float(G), centre

    def potential(self, r):
        r = np.asarray(r, dtype=np.float64)
        return -self.G * self.M / np.sqrt(r * r + self.a ** 2)

    def dphi_dr(self, r):
        r = np.asarray(r, dtype=np.float64)
        return self.G * self.M * r / (r * r + self.a ** 2) ** 1.5

    def mass(self, r):
        r = np.asarray(r, dtype=np.float64)
        return self.M * r ** 3 / (r * r + self.a ** 2) ** 1.5

    def density(self, r):
        r = np.asarray(r, dtype=np.float64)
        return 3.0 * self.M / (4.0 * math.pi * self.a ** 3) * (1.0 + (r / self.a) ** 2) ** -2.5

    def radius_of_mass_fraction(self, x):
        """r with M(<r) = x M: a (x^(-2/3) - 1)^(-1/2)."""
        x = np.asarray(x, dtype=np.float64)
        return self.a / np.sqrt(x ** (-2.0 / 3.0) - 1.0)

    def distribution_function(self, E):
        """Isotropic f(E) = 24 sqrt(2) / (7 pi^3) a^2 / (G^5 M^4) (-E)^(7/2) (E < 0; else 0)."""
        e = np.maximum(-np.asarray(E, dtype=np.float64), 0.0)
        return 24.0 * math.sqrt(2.0) / (7.0 * math.pi ** 3) * self.a ** 2 / (
            self.G ** 5 * self.M ** 4) * e ** 3.5

    def potential_energy(self):
        """W = -3 pi G M^2 / (32 a) of the untruncated sphere."""
        return -3.0 * math.pi * self.G * self.M ** 2 / (32.0 * self.a)

    def dynamical_time(self):
        """t_dyn = sqrt(a^3 / (G M)), the unit the Plummer scene counts in."""
        return math.sqrt(self.a ** 3 / (self.G * self.M))


class Hernquist(Potential):
    """Hernquist (1990) sphere: rho = M a / (2 pi r (r + a)^3); Phi = -G M / (r_e + a) with
    r_e = sqrt(r^2 + eps^2) (Kestrel's HernquistPotential; eps = 0 gives Hernquist's eq. 5)."""

    name = "hernquist"

    def __init__(self, mass=1.0, scale=1.0, G=1.0, epsilon=0.0, centre=(0.0, 0.0, 0.0)):
        self.M, self.a, self.G = float(mass), float(scale), float(G)
        self.eps, self.centre = float(epsilon), centre

    def potential(self, r):
        r = np.asarray(r, dtype=np.float64)
        return -self.G * self.M / (np.sqrt(r * r + self.eps ** 2) + self.a)

    def dphi_dr(self, r):
        r = np.asarray(r, dtype=np.float64)
        re = np.sqrt(r * r + self.eps ** 2)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(re > 0, self.G * self.M * r / (re * (re + self.a) ** 2), 0.0)

    def mass(self, r):
        """M(<r) = M r^2 / (r + a)^2 (unsoftened)."""
        r = np.asarray(r, dtype=np.float64)
        return self.M * r * r / (r + self.a) ** 2

    def density(self, r):
        r = np.asarray(r, dtype=np.float64)
        return self.M * self.a / (2.0 * math.pi * r * (r + self.a) ** 3)

    def radius_of_mass_fraction(self, x):
        """r with M(<r) = x M: a sqrt(x) / (1 - sqrt(x))."""
        s = np.sqrt(np.asarray(x, dtype=np.float64))
        return self.a * s / (1.0 - s)

    def distribution_function(self, E):
        """Isotropic f(E) of Hernquist (1990), eq. 17, with q = sqrt(-a E / (G M)),
        v_g = sqrt(G M / a):
          f = M / (8 sqrt(2) pi^3 a^3 v_g^3) (1 - q^2)^(-5/2)
              [3 asin q + q (1 - q^2)^(1/2) (1 - 2 q^2) (8 q^4 - 8 q^2 - 3)]
        (0 for E >= 0)."""
        E = np.asarray(E, dtype=np.float64)
        q2 = np.clip(-self.a * E / (self.G * self.M), 0.0, 1.0 - 1e-15)
        q = np.sqrt(q2)
        vg = math.sqrt(self.G * self.M / self.a)
        pre = self.M / (8.0 * math.sqrt(2.0) * math.pi ** 3 * self.a ** 3 * vg ** 3)
        bracket = 3.0 * np.arcsin(q) + q * np.sqrt(1.0 - q2) * (1.0 - 2.0 * q2) * (
            8.0 * q2 * q2 - 8.0 * q2 - 3.0)
        return np.where(E < 0.0, pre * bracket / (1.0 - q2) ** 2.5, 0.0)

    def radial_velocity_dispersion(self, r):
        """sigma_r^2(r) of the isotropic model, Hernquist (1990) eq. 10 (eps = 0)."""
        x = np.asarray(r, dtype=np.float64) / self.a
        vg2 = self.G * self.M / self.a
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (x * (1 + x) ** 3 * np.log((1 + x) / x)
                 - x / (12 * (1 + x)) * (25 + 52 * x + 42 * x ** 2 + 12 * x ** 3))
        return vg2 * s

    def potential_energy(self):
        """W = -G M^2 / (6 a) of the untruncated sphere."""
        return -self.G * self.M ** 2 / (6.0 * self.a)

    def dynamical_time(self):
        return math.sqrt(self.a ** 3 / (self.G * self.M))


class PointMass(Potential):
    name = "point_mass"

    def __init__(self, mass=1.0, G=1.0, centre=(0.0, 0.0, 0.0)):
        self.M, self.G, self.centre = float(mass), float(G), centre

    def potential(self, r):
        return -self.G * self.M / np.asarray(r, dtype=np.float64)

    def dphi_dr(self, r):
        r = np.asarray(r, dtype=np.float64)
        return self.G * self.M / (r * r)

    def mass(self, r):
        return np.full_like(np.asarray(r, dtype=np.float64), self.M)


class IsothermalSphere(Potential):
    """Phi = vrot^2 ln(sqrt(r^2 + eps^2)); a = -vrot^2 r_vec / (r^2 + eps^2)."""

    name = "isothermal_sphere"

    def __init__(self, vrot=1.0, epsilon=0.0, G=1.0, centre=(0.0, 0.0, 0.0)):
        self.vrot, self.eps, self.G, self.centre = float(vrot), float(epsilon), float(G), centre

    def potential(self, r):
        r = np.asarray(r, dtype=np.float64)
        return 0.5 * self.vrot ** 2 * np.log(r * r + self.eps ** 2)

    def dphi_dr(self, r):
        r = np.asarray(r, dtype=np.float64)
        return self.vrot ** 2 * r / (r * r + self.eps ** 2)

    def mass(self, r):
        """M(<r) = r^2 dPhi/dr / G = vrot^2 r^3 / (G (r^2 + eps^2))."""
        r = np.asarray(r, dtype=np.float64)
        return r * r * self.dphi_dr(r) / self.G


class NFW(Potential):
    """NFW halo (Navarro, Frenk & White 1996) with the softening of Kestrel's NFWPotential."""

    name = "nfw"

    def __init__(self, M_200=1.0, concentration=10.0, critical_density=1e-3, epsilon=0.0,
                 G=1.0, centre=(0.0, 0.0, 0.0)):
        self.M200, self.c, self.rho_crit = float(M_200), float(concentration), float(
            critical_density)
        self.eps, self.G, self.centre = float(epsilon), float(G), centre
        self.R200 = (3.0 * self.M200 / (4.0 * math.pi * 200.0 * self.rho_crit)) ** (1.0 / 3.0)
        self.rs = self.R200 / self.c
        self.fc = math.log(1.0 + self.c) - self.c / (1.0 + self.c)

    def potential(self, r):
        r = np.asarray(r, dtype=np.float64)
        re = np.sqrt(r * r + self.eps ** 2)
        return -self.G * self.M200 / self.fc * np.log1p(re / self.rs) / re

    def dphi_dr(self, r):
        r = np.asarray(r, dtype=np.float64)
        re = np.sqrt(r * r + self.eps ** 2)
        x = re / self.rs
        # d/dre [-ln(1 + re/rs) / re] = ln(1 + x) / re^2 - 1 / (re (rs + re)); times dre/dr = r/re
        dphi_dre = self.G * self.M200 / self.fc * (np.log1p(x) / re ** 2
                                                    - 1.0 / (re * (self.rs + re)))
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(re > 0, dphi_dre * r / re, 0.0)

    def mass(self, r):
        """M(<r) = M_200 (ln(1 + x) - x / (1 + x)) / f(c), x = r / r_s (unsoftened)."""
        x = np.asarray(r, dtype=np.float64) / self.rs
        return self.M200 * (np.log1p(x) - x / (1.0 + x)) / self.fc


class Truncated(Potential):
    """A model with all its mass beyond r_t removed (the potential of truncated_potential):
    inside r_t the model's forces, outside those of the point mass M(<r_t)."""

    def __init__(self, model, r_t):
        self.model, self.r_t = model, float(r_t)
        self.G, self.centre = model.G, model.centre
        self.M = float(model.mass(self.r_t))
        self.name = f"truncated {model.name}"

    def potential(self, r):
        return truncated_potential(self.model, r, self.r_t)

    def dphi_dr(self, r):
        r = np.asarray(r, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(r <= self.r_t, self.model.dphi_dr(r), self.G * self.M / (r * r))

    def mass(self, r):
        return np.minimum(self.model.mass(r), self.M)

    def density(self, r):
        r = np.asarray(r, dtype=np.float64)
        return np.where(r <= self.r_t, self.model.density(r), 0.0)


EXTERNAL_POTENTIALS = {
    # Physics:external_potential -> (YAML section, class, {constructor argument: YAML key})
    "point_mass": ("PointMassPotential", PointMass, {"mass": "mass"}),
    "isothermal_sphere": ("IsothermalPotential", IsothermalSphere,
                          {"vrot": "vrot", "epsilon": "epsilon"}),
    "hernquist": ("HernquistPotential", Hernquist,
                  {"mass": "mass", "scale": "scalelength", "epsilon": "epsilon"}),
    "nfw": ("NFWPotential", NFW, {"M_200": "M_200", "concentration": "concentration",
                                  "critical_density": "critical_density",
                                  "epsilon": "epsilon"}),
}


def external_potential(name, section, G=1.0, box_size=None):
    """The Potential for Physics:external_potential `name` from its YAML section (a dict).

    The centre is section['position']; with useabspos: 0 it is taken relative to the box centre
    (box_size needed)."""
    if name not in EXTERNAL_POTENTIALS:
        raise ValueError(f"unknown external potential '{name}' "
                         f"(known: {', '.join(EXTERNAL_POTENTIALS)})")
    _, cls, keys = EXTERNAL_POTENTIALS[name]
    kwargs = {arg: float(section[key]) for arg, key in keys.items() if key in section}
    centre = np.asarray(section.get("position", [0.0, 0.0, 0.0]), dtype=np.float64)
    if not int(section.get("useabspos", 1)):
        if box_size is None:
            raise ValueError("useabspos: 0 needs the box size")
        centre = centre + 0.5 * np.asarray(box_size, dtype=np.float64)
    return cls(G=G, centre=tuple(centre), **kwargs)


def truncated_potential(model, r, r_t):
    """Phi(r) of `model` with all mass beyond r_t removed: for r <= r_t the full potential less
    the (constant) contribution of the removed shell, -G M(<r_t) / r outside."""
    r = np.asarray(r, dtype=np.float64)
    mt = float(model.mass(r_t))
    shift = -float(model.potential(r_t)) - model.G * mt / r_t
    with np.errstate(divide="ignore"):
        return np.where(r <= r_t, model.potential(r) + shift, -model.G * mt / r)


# ---------------------------------------------------------------------------------------------
# Orbits


def orbit_turning_points(potential, E, L):
    """(r_p, r_a) of the orbit with specific energy E and angular momentum L > 0: the roots of
    F(r) = 2 (E - Phi(r)) - L^2 / r^2 on either side of its maximum."""
    def F(r):
        return 2.0 * (E - float(potential.potential(r))) - L * L / (r * r)

    # the maximum of F: the circular-orbit radius r_c for L, where r^3 dPhi/dr = L^2 (r^3 dPhi/dr
    # increases with r for every model here)
    def G(s):
        r = math.exp(s)
        return r ** 3 * float(potential.dphi_dr(r)) - L * L

    lo_s, hi_s = -1.0, 1.0
    while G(lo_s) > 0.0:
        lo_s -= 2.0
    while G(hi_s) < 0.0:
        hi_s += 2.0
    rc = math.exp(optimize.brentq(G, lo_s, hi_s, xtol=1e-14))
    if F(rc) <= 0.0:
        raise ValueError(f"no bound orbit with E = {E}, L = {L} (max F = {F(rc)})")
    lo = rc
    while F(lo) > 0.0:
        lo *= 0.5
        if lo < 1e-300:
            raise ValueError("pericentre not found")
    hi = rc
    while F(hi) > 0.0:
        hi *= 2.0
        if hi > 1e300:
            raise ValueError("unbound orbit: apocentre not found")
    r_p = optimize.brentq(F, lo, rc, xtol=1e-15 * rc, rtol=1e-15, maxiter=500)
    r_a = optimize.brentq(F, rc, hi, xtol=1e-15 * rc, rtol=1e-15, maxiter=500)
    return r_p, r_a


def radial_period(potential, E, L):
    """Radial period T_r = 2 int_{r_p}^{r_a} dr / sqrt(2 (E - Phi) - L^2/r^2) and azimuthal
    advance per radial period dphi = 2 int L / r^2 dr / sqrt(...) (Binney & Tremaine 2008,
    eqs. 3.17 and 3.18b).  Returns dict(T_r, dphi, r_p, r_a)."""
    r_p, r_a = orbit_turning_points(potential, E, L)
    rm, dr = 0.5 * (r_a + r_p), 0.5 * (r_a - r_p)

    def F(r):
        return 2.0 * (E - float(potential.potential(r))) - L * L / (r * r)

    def integrand(theta, power):
        r = rm + dr * math.sin(theta)
        f = F(r)
        c = dr * math.cos(theta)
        if f <= 0.0 or c <= 0.0:
            # at the endpoints the ratio c / sqrt(F) tends to a finite limit; quad does not
            # sample the endpoints, so this only guards against round-off next to them
            return 0.0
        return c / math.sqrt(f) / r ** power

    opts = dict(epsabs=0.0, epsrel=1e-12, limit=200)
    with warnings.catch_warnings():
        # quad may report round-off for nearly circular orbits (the interval in r is tiny);
        # the results agree with a fine-step leapfrog to 1e-8 (tests/python/test_gravity_scenes.py)
        warnings.simplefilter("ignore", integrate.IntegrationWarning)
        t, _ = integrate.quad(integrand, -0.5 * math.pi, 0.5 * math.pi, args=(0,), **opts)
        p, _ = integrate.quad(integrand, -0.5 * math.pi, 0.5 * math.pi, args=(2,), **opts)
    return {"T_r": 2.0 * t, "dphi": 2.0 * L * p, "r_p": r_p, "r_a": r_a}


def apocentre_velocity(potential, r_p, r_a):
    """Tangential speed at apocentre r_a of the orbit with pericentre r_p (from energy and
    angular momentum conservation: v_a^2 (r_a^2 / r_p^2 - 1) = 2 (Phi(r_a) - Phi(r_p)))."""
    dphi = float(potential.potential(r_a)) - float(potential.potential(r_p))
    return math.sqrt(2.0 * dphi / ((r_a / r_p) ** 2 - 1.0))


def leapfrog(potential, x, v, dt, steps, every=1):
    """Kick-drift-kick leapfrog in `potential` (offsets x from its centre, (N, 3)), fixed dt.
    Returns (times, positions (S, N, 3), velocities (S, N, 3)) every `every` steps."""
    x = np.array(x, dtype=np.float64, ndmin=2)
    v = np.array(v, dtype=np.float64, ndmin=2)
    times, xs, vs = [0.0], [x.copy()], [v.copy()]
    a = potential.acceleration(x)
    for i in range(1, steps + 1):
        v += 0.5 * dt * a
        x += dt * v
        a = potential.acceleration(x)
        v += 0.5 * dt * a
        if i % every == 0:
            times.append(i * dt)
            xs.append(x.copy())
            vs.append(v.copy())
    return np.array(times), np.array(xs), np.array(vs)


# Hermite interpolation on [0, 1]: columns are the coefficients of s^0 .. s^5 of the basis
# polynomials for (x0, h v0, x1, h v1) (cubic) and (x0, h v0, h^2 a0, x1, h v1, h^2 a1) (quintic).
_HERMITE3 = np.array([[1, 0, -3, 2, 0, 0], [0, 1, -2, 1, 0, 0],
                      [0, 0, 3, -2, 0, 0], [0, 0, -1, 1, 0, 0]], dtype=np.float64)
_HERMITE5 = np.array([[1, 0, 0, -10, 15, -6], [0, 1, 0, -6, 8, -3], [0, 0, 0.5, -1.5, 1.5, -0.5],
                      [0, 0, 0, 10, -15, 6], [0, 0, 0, -4, 7, -3], [0, 0, 0, 0.5, -1, 0.5]],
                     dtype=np.float64)


def hermite_segment(h, x0, v0, x1, v1, a0=None, a1=None):
    """The Hermite polynomial through positions, velocities (and accelerations, if given) at
    both ends of an interval of length h, as a function s in [0, 1] -> (position, velocity)."""
    if a0 is None or a1 is None:
        basis, data = _HERMITE3, np.array([x0, h * v0, x1, h * v1])
    else:
        basis, data = _HERMITE5, np.array([x0, h * v0, h * h * a0, x1, h * v1, h * h * a1])
    coeff = basis.T @ data                       # (6, 3): coefficients of s^k
    dcoeff = coeff[1:] * np.arange(1, 6)[:, None] / h

    def at(s):
        powers = s ** np.arange(6)
        return powers @ coeff, powers[:5] @ dcoeff

    return at


def pericentre_passages(t, x, v, a=None):
    """Times and positions of the pericentres of one particle's sampled orbit.

    t: (S,) times; x, v (and a): (S, 3) offsets from the potential's centre, velocities (and
    accelerations).  Between two samples where x.v changes sign from - to +, the orbit is
    interpolated with the Hermite polynomial through x, v (and a: quintic, error O(dt^6); cubic
    without) at both ends, and the root of x_H . v_H is found by Brent's method.
    Returns (times (P,), positions (P, 3))."""
    t = np.asarray(t, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    a = None if a is None else np.asarray(a, dtype=np.float64)
    rv = np.sum(x * v, axis=1)
    times, points = [], []
    for i in np.nonzero((rv[:-1] < 0.0) & (rv[1:] >= 0.0))[0]:
        h = t[i + 1] - t[i]
        seg = hermite_segment(h, x[i], v[i], x[i + 1], v[i + 1],
                              None if a is None else a[i], None if a is None else a[i + 1])

        def g(s):
            pos, vel = seg(s)
            return float(np.dot(pos, vel))

        if g(0.0) < 0.0 < g(1.0):
            s = optimize.brentq(g, 0.0, 1.0, xtol=1e-14)
        else:   # the polynomial does not bracket the root: take the nearer sample
            s = 0.0 if abs(rv[i]) < abs(rv[i + 1]) else 1.0
        times.append(t[i] + s * h)
        points.append(seg(s)[0])
    return np.array(times), np.array(points).reshape(-1, 3)


def time_from_pericentre(potential, E, L, r):
    """Time and azimuth (tau, psi) along the orbit (E, L) from its pericentre out to radius r:
    tau = int_{r_p}^{r} dr / sqrt(F), psi = int_{r_p}^{r} L dr / (r^2 sqrt(F)),
    F = 2 (E - Phi) - L^2 / r^2, with r = r_m + (r_a - r_p)/2 sin(theta) (finite integrands).
    r is clamped to [r_p, r_a]."""
    r_p, r_a = orbit_turning_points(potential, E, L)
    rm, dr = 0.5 * (r_a + r_p), 0.5 * (r_a - r_p)
    theta_r = math.asin(min(1.0, max(-1.0, (r - rm) / dr)))

    def integrand(theta, power):
        rr = rm + dr * math.sin(theta)
        f = 2.0 * (E - float(potential.potential(rr))) - L * L / (rr * rr)
        c = dr * math.cos(theta)
        if f <= 0.0 or c <= 0.0:
            return 0.0
        return c / math.sqrt(f) / rr ** power

    if theta_r <= -0.5 * math.pi:
        return 0.0, 0.0
    # absolute tolerance: 1e-13 of the half radial period's scale (the interval can be tiny)
    scale = dr / math.sqrt(max(2.0 * (E - float(potential.potential(rm))) - L * L / (rm * rm),
                               1e-300))
    opts = dict(epsabs=1e-13 * scale, epsrel=1e-12, limit=200)
    with warnings.catch_warnings():
        # quad may report round-off on short intervals next to r_p; the results agree with a
        # fine-step leapfrog to 1e-8 (tests/python/test_gravity_scenes.py)
        warnings.simplefilter("ignore", integrate.IntegrationWarning)
        tau, _ = integrate.quad(integrand, -0.5 * math.pi, theta_r, args=(0,), **opts)
        opts["epsabs"] = 1e-13 * scale / rm ** 2
        psi, _ = integrate.quad(integrand, -0.5 * math.pi, theta_r, args=(2,), **opts)
    return tau, L * psi


def pericentres_from_samples(potential, t, x, v):
    """Pericentre passages of one particle from samples of its orbit, for the period check.

    t: (S,) times; x, v: (S, 3) offsets from the potential's centre and velocities.  For each
    pair of samples between which x.v changes sign from - to +, the one nearer to the
    pericentre (in orbital time) gives its time: t_i + tau or t_i - tau, tau the time from the
    pericentre to r_i on the orbit (E_i, L_i) of that sample in the analytic potential
    (time_from_pericentre), and the pericentre's position angle in the plane of the sample's
    angular momentum.  So the result does not depend on the sampling (two samples per period
    suffice) and its errors are those of the sampled states themselves.
    Returns (times (P,), unit vectors towards the pericentres (P, 3))."""
    t = np.asarray(t, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    rv = np.sum(x * v, axis=1)
    times, directions = [], []
    for i in np.nonzero((rv[:-1] < 0.0) & (rv[1:] >= 0.0))[0]:
        best = None
        for j, sign in ((i, +1.0), (i + 1, -1.0)):
            r = float(np.sqrt(np.dot(x[j], x[j])))
            Lvec = np.cross(x[j], v[j])
            L = float(np.sqrt(np.dot(Lvec, Lvec)))
            E = 0.5 * float(np.dot(v[j], v[j])) + float(potential.potential(r))
            tau, psi = time_from_pericentre(potential, E, L, r)
            if best is None or tau < best[0]:
                # rotate x_j by sign * psi about L (the orbit runs anticlockwise about L)
                n = Lvec / L
                e1 = x[j] / r
                e2 = np.cross(n, e1)
                ang = sign * psi
                best = (tau, t[j] + sign * tau, math.cos(ang) * e1 + math.sin(ang) * e2)
        times.append(best[1])
        directions.append(best[2])
    return np.array(times), np.array(directions).reshape(-1, 3)


def apsidal_precession(directions, normal):
    """Apsidal precession per radial period, dphi - 2 pi wrapped into (-pi, pi], from successive
    pericentre directions in the plane with the given normal (the sense of rotation): 0 for a
    Kepler orbit, dphi_exact - 2 pi (negative) in an extended mass distribution."""
    d = np.asarray(directions, dtype=np.float64)
    n = np.asarray(normal, dtype=np.float64) / np.linalg.norm(normal)
    return np.array([math.atan2(float(np.dot(np.cross(a, b), n)), float(np.dot(a, b)))
                     for a, b in zip(d[:-1], d[1:])])


def wrap_angle(a):
    """a wrapped into (-pi, pi]."""
    return math.pi - (math.pi - a) % (2.0 * math.pi)


# ---------------------------------------------------------------------------------------------
# Samplers


def _isotropic(n, rng):
    """n unit vectors, uniform on the sphere."""
    cos_t = rng.uniform(-1.0, 1.0, n)
    phi = rng.uniform(0.0, 2.0 * math.pi, n)
    sin_t = np.sqrt(1.0 - cos_t * cos_t)
    return np.stack([sin_t * np.cos(phi), sin_t * np.sin(phi), cos_t], axis=1)


def _recentre(pos, vel):
    return pos - pos.mean(axis=0), vel - vel.mean(axis=0)


def sample_plummer(n, mass=1.0, scale=1.0, G=1.0, mass_fraction=0.999, seed=1234):
    """Equal-mass particles from the isotropic Plummer distribution function (Aarseth, Henon &
    Wielen 1974).

    Radii: r = a (X^(-2/3) - 1)^(-1/2), X uniform in (0, mass_fraction): the sphere is truncated
    at the radius enclosing `mass_fraction` of M (0.999: r_t = 38.7 a) and every particle has
    mass mass_fraction M / n, so inside r_t the model is the untruncated one.
    Speeds: v = q v_esc(r), v_esc = sqrt(2 G M) (r^2 + a^2)^(-1/4), q from
    g(q) = q^2 (1 - q^2)^(7/2) by rejection (g < 0.1); isotropic directions.
    Centre of mass and mean velocity are removed.  Returns (positions, velocities, masses)."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, mass_fraction, n)
    while np.any(x <= 0.0):
        bad = x <= 0.0
        x[bad] = rng.uniform(0.0, mass_fraction, int(bad.sum()))
    r = scale / np.sqrt(x ** (-2.0 / 3.0) - 1.0)
    q = np.empty(n)
    todo = np.arange(n)
    while todo.size:
        qt = rng.uniform(0.0, 1.0, todo.size)
        y = rng.uniform(0.0, 0.1, todo.size)
        ok = y < qt * qt * (1.0 - qt * qt) ** 3.5
        q[todo[ok]] = qt[ok]
        todo = todo[~ok]
    v = q * math.sqrt(2.0 * G * mass) * (r * r + scale * scale) ** -0.25
    pos = r[:, None] * _isotropic(n, rng)
    vel = v[:, None] * _isotropic(n, rng)
    pos, vel = _recentre(pos, vel)
    return pos, vel, np.full(n, mass_fraction * mass / n)


def sample_hernquist(n, mass=1.0, scale=1.0, G=1.0, r_max=100.0, seed=1234):
    """Equal-mass particles from the isotropic Hernquist (1990) distribution function.

    Radii: r = a sqrt(X) / (1 - sqrt(X)), X uniform in (0, M(<r_max)/M): truncated at r_max
    (100 a: 98.0 % of M), each particle of mass M(<r_max) / n, so inside r_max the model is the
    untruncated one.  Speeds: v = x v_esc(r), v_esc = sqrt(2 G M / (r + a)), x in [0, 1] by
    rejection against p(x) ~ x^2 f(E), E = -psi (1 - x^2), psi = G M / (r + a), f of
    Hernquist's eq. 17; the bound is 1.2 x the largest p on a geometric grid of 400 x values
    per particle.  Isotropic directions; centre of mass and mean velocity removed.
    Returns (positions, velocities, masses)."""
    model = Hernquist(mass, scale, G)
    rng = np.random.default_rng(seed)
    x_max = float(model.mass(r_max)) / mass
    X = rng.uniform(0.0, x_max, n)
    while np.any(X <= 0.0):
        bad = X <= 0.0
        X[bad] = rng.uniform(0.0, x_max, int(bad.sum()))
    r = model.radius_of_mass_fraction(X)
    psi = G * mass / (r + scale)

    def p(xv, ps):
        return xv * xv * model.distribution_function(-ps * (1.0 - xv * xv))

    grid = np.concatenate([[0.0], np.geomspace(1e-5, 1.0 - 1e-9, 400)])
    bound = np.zeros(n)
    for start in range(0, n, 4096):
        sl = slice(start, min(n, start + 4096))
        bound[sl] = 1.2 * np.max(p(grid[None, :], psi[sl, None]), axis=1)
    xs = np.empty(n)
    todo = np.arange(n)
    while todo.size:
        xt = rng.uniform(0.0, 1.0, todo.size)
        y = rng.uniform(0.0, 1.0, todo.size) * bound[todo]
        ok = y < p(xt, psi[todo])
        xs[todo[ok]] = xt[ok]
        todo = todo[~ok]
    v = xs * np.sqrt(2.0 * psi)
    pos = r[:, None] * _isotropic(n, rng)
    vel = v[:, None] * _isotropic(n, rng)
    pos, vel = _recentre(pos, vel)
    return pos, vel, np.full(n, x_max * mass / n)


# ---------------------------------------------------------------------------------------------
# Measurements


def centre_of_mass(pos, mass):
    m = np.broadcast_to(np.asarray(mass, dtype=np.float64), (pos.shape[0],))
    return np.sum(pos * m[:, None], axis=0) / np.sum(m)


def shrinking_sphere_centre(pos, mass, shrink=0.975, n_min=1000, fraction_min=0.01):
    """Density centre by the shrinking-sphere method (Power et al. 2003, sect. 2.2.2): the
    centre of mass of the particles within a sphere that shrinks by `shrink` per iteration,
    recentred each time, until it holds fewer than max(n_min, fraction_min N) particles."""
    pos = np.asarray(pos, dtype=np.float64)
    m = np.broadcast_to(np.asarray(mass, dtype=np.float64), (pos.shape[0],))
    c = centre_of_mass(pos, m)
    radius = np.sqrt(np.max(np.sum((pos - c) ** 2, axis=1)))
    stop = max(n_min, int(fraction_min * pos.shape[0]))
    sel = np.arange(pos.shape[0])
    while True:
        d2 = np.sum((pos[sel] - c) ** 2, axis=1)
        inside = d2 <= radius * radius
        if inside.sum() < stop:
            return c
        sel = sel[inside]
        c = centre_of_mass(pos[sel], m[sel])
        radius *= shrink


def lagrangian_radii(pos, mass, centre, fractions=(0.1, 0.5, 0.9)):
    """Radii about `centre` enclosing the given fractions of the total mass (linear
    interpolation in the cumulative mass of the sorted radii)."""
    pos = np.asarray(pos, dtype=np.float64)
    m = np.broadcast_to(np.asarray(mass, dtype=np.float64), (pos.shape[0],))
    r = np.sqrt(np.sum((pos - np.asarray(centre)) ** 2, axis=1))
    order = np.argsort(r)
    cum = np.cumsum(m[order])
    cum /= cum[-1]
    return np.interp(np.asarray(fractions, dtype=np.float64), cum, r[order])


def direct_potential_energy(pos, mass, G=1.0, softening=0.0, block=2048):
    """W = -G sum_{i<j} m_i m_j / sqrt(r_ij^2 + softening^2) by direct summation (O(N^2))."""
    pos = np.asarray(pos, dtype=np.float64)
    n = pos.shape[0]
    m = np.broadcast_to(np.asarray(mass, dtype=np.float64), (n,))
    w = 0.0
    for start in range(0, n, block):
        stop = min(n, start + block)
        d = pos[start:stop, None, :] - pos[None, :, :]
        r = np.sqrt(np.sum(d * d, axis=2) + softening * softening)
        idx = np.arange(start, stop)
        r[idx - start, idx] = np.inf
        w += np.sum(m[start:stop, None] * m[None, :] / r)
    return -0.5 * G * w


def kinetic_energy(vel, mass):
    m = np.broadcast_to(np.asarray(mass, dtype=np.float64), (vel.shape[0],))
    return 0.5 * float(np.sum(m * np.sum(vel * vel, axis=1)))


def virial_ratio_direct(pos, vel, mass, G=1.0, n_sample=2000, seed=0):
    """2 K / |W| of a random subsample of n_sample particles (masses scaled by N / n_sample so
    that the subsample has the total mass), W by direct summation.  Returns (ratio, K, W)."""
    n = pos.shape[0]
    m = np.broadcast_to(np.asarray(mass, dtype=np.float64), (n,))
    if n > n_sample:
        pick = np.random.default_rng(seed).choice(n, n_sample, replace=False)
        pos, vel, m = pos[pick], vel[pick], m[pick] * (m.sum() / m[pick].sum())
    k = kinetic_energy(vel, m)
    w = direct_potential_energy(pos, m, G)
    return 2.0 * k / abs(w), k, w


# ---------------------------------------------------------------------------------------------
# Initial conditions


def write_collisionless_ic(filename, coordinates, velocities, masses, box_size, part_type=1,
                           ids=None, units=None, time=0.0):
    """Write collisionless particles (PartType1 dark matter by default, or PartType4) in SWIFT's
    IC layout: Header (BoxSize, NumPart_*, MassTable of zeros, Time, Dimension 3), Units, and
    PartType<t> with Coordinates, Velocities, Masses, ParticleIDs (default 1..N).  Written to a
    temporary name and renamed, like ic_writer.write_ic."""
    from .ic_writer import UNIT_KEYS, _as_scalars, _as_vectors, write_particle_file

    if part_type not in (1, 4):
        raise ValueError(f"part_type must be 1 or 4, got {part_type}")
    coordinates = np.asarray(coordinates, dtype=np.float64)
    n = coordinates.shape[0]
    pos = _as_vectors(coordinates, n, "coordinates")
    vel = _as_vectors(velocities, n, "velocities")
    mass = _as_scalars(masses, n, "masses")
    ids = np.arange(1, n + 1, dtype=np.uint64) if ids is None else np.asarray(ids, np.uint64)
    if ids.shape != (n,):
        raise ValueError(f"ids: expected shape ({n},), got {ids.shape}")
    box = np.broadcast_to(np.asarray(box_size, dtype=np.float64), (3,)).copy()
    for name, a in (("coordinates", pos), ("velocities", vel), ("masses", mass)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name}: non-finite values")
    if np.any(mass <= 0):
        raise ValueError("masses must be > 0")
    if np.any(pos < 0.0) or np.any(pos >= box):
        raise ValueError("coordinates outside the box [0, BoxSize)")
    unit_values = {k: 1.0 for k in UNIT_KEYS}
    unit_values.update({k: float(v) for k, v in (units or {}).items()})
    return write_particle_file(filename, part_type, {
        "Coordinates": pos, "Velocities": vel, "Masses": mass, "ParticleIDs": ids},
        box, 3, unit_values, time)
