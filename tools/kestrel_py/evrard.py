"""The Evrard (1988) adiabatic collapse: initial state and a 1D spherical reference solution.

Initial state (G = M = R = 1): gas at rest with rho = M / (2 pi R^2 r) for r < R (so
M(<r) = M r^2 / R^2), specific internal energy u = 0.05 G M / R, gamma = 5/3; vacuum outside.
E_pot(0) = -2/3 G M^2 / R, E_int(0) = 0.05, E_kin(0) = 0.

Reference: `solve` integrates the spherically symmetric equations of gas dynamics with
self-gravity in Lagrangian form (mass shells, staggered: velocities on the shell interfaces,
density and internal energy in the shells) with the artificial viscosity of von Neumann &
Richtmyer (1950), q = rho (c2 du^2 - c1 c_s du) in compressing shells (Richtmyer & Morton
1967, ch. 12), and the gravity of the enclosed mass on each interface, -G m(<r_i) / r_i^2.
Time stepping is predictor-corrector with the compatible energy update of Caramana, Burton,
Shashkov & Whalen (1998): each shell's heating is minus the work its pressure and viscous
forces do on its two interfaces, so the total energy is conserved to the corrector's
convergence.  Vacuum (P = 0) outside the last shell.  Shells are equally spaced in radius
initially (their masses grow as r), which resolves the centre where the bounce happens.
This is a numerical solution computed here, not a published one: its convergence with the
number of shells is checked in tests/python/test_gravity_scenes.py.
"""

import math

import numpy as np

GAMMA = 5.0 / 3.0
U0 = 0.05


def initial_density(r, M=1.0, R=1.0):
    r = np.asarray(r, dtype=np.float64)
    return np.where(r < R, M / (2.0 * math.pi * R * R * r), 0.0)


def initial_potential_energy(M=1.0, R=1.0, G=1.0):
    """W = -G int M(<r) dM / r = -2/3 G M^2 / R."""
    return -2.0 / 3.0 * G * M * M / R


class Solution:
    """Output of `solve`: energies (arrays over `times`) and profiles at the requested times.

    profiles[t] = dict(r (shell centres: cube root of the mean of the interface cubes), rho,
    v (the mean of the two interface velocities), u, P, A = P / rho^gamma, m (the mass
    coordinate of the shell centre: the mass inside the shell plus half its own))."""

    def __init__(self):
        self.times = []
        self.E_kin = []
        self.E_int = []
        self.E_pot = []
        self.profiles = {}

    @property
    def E_tot(self):
        return np.asarray(self.E_kin) + np.asarray(self.E_int) + np.asarray(self.E_pot)


def solve(t_end=3.0, n_shells=1000, profile_times=(0.8,), energy_interval=0.01, gamma=GAMMA,
          u0=U0, G=1.0, M=1.0, R=1.0, cfl=0.2, c_quadratic=2.0, c_linear=0.3, correctors=2):
    """Integrate the collapse to t_end; returns a Solution (with .steps)."""
    n = int(n_shells)
    r = np.linspace(0.0, R, n + 1)                    # interfaces; r[0] = 0 stays
    m_edge = M * (r / R) ** 2                         # mass inside each interface
    dm = np.diff(m_edge)                              # shell masses
    mu = np.empty(n + 1)                              # node masses
    mu[1:-1] = 0.5 * (dm[:-1] + dm[1:])
    mu[-1] = 0.5 * dm[-1]
    mu[0] = np.inf                                    # the centre does not move
    u = np.zeros(n + 1)
    e = np.full(n, u0 * G * M / R)                    # specific internal energies
    four_pi = 4.0 * math.pi

    def volumes(rr):
        return four_pi / 3.0 * (rr[1:] ** 3 - rr[:-1] ** 3)

    def pressures(rr, uu, ee):
        rho = dm / volumes(rr)
        P = (gamma - 1.0) * rho * ee
        du = np.diff(uu)
        cs = np.sqrt(gamma * P / rho)
        q = np.where(du < 0.0, rho * (c_quadratic * du * du - c_linear * cs * du), 0.0)
        return rho, P, q, cs

    def forces(rr, ptot):
        """Force of each shell on its outer node (+) and inner node (-): dV/dr_i P."""
        outer = four_pi * rr[1:] ** 2 * ptot
        inner = -four_pi * rr[:-1] ** 2 * ptot
        return outer, inner

    def node_force(outer, inner, r_a, r_b):
        """Pressure + viscous forces on the nodes and gravity -G mu m / (r_a r_b)."""
        F = np.zeros(n + 1)
        F[1:] += outer
        F[:-1] += inner
        F[1:] -= G * mu[1:] * m_edge[1:] / (r_a[1:] * r_b[1:])
        F[0] = 0.0
        return F

    def heating(outer, inner, ubar):
        """de of each shell: minus the work its forces do on its two nodes, per unit mass."""
        return -(outer * ubar[1:] + inner * ubar[:-1]) / dm

    def energies(rr, uu, ee):
        # W = -G sum_i mu_i m(<r_i) / r_i: the potential of the nodal gravity forces
        kin = 0.5 * float(np.sum(mu[1:] * uu[1:] ** 2))
        pot = -G * float(np.sum(mu[1:] * m_edge[1:] / rr[1:]))
        return kin, float(np.sum(dm * ee)), pot

    sol = Solution()
    pending = sorted(set(float(t) for t in profile_times if 0.0 <= t <= t_end))
    next_energy = 0.0
    t = 0.0
    dt_prev = 0.0
    steps = 0
    while True:
        rho, P, q, cs = pressures(r, u, e)
        if t >= next_energy - 1e-9 * energy_interval:
            k, i, w = energies(r, u, e)
            sol.times.append(t)
            sol.E_kin.append(k)
            sol.E_int.append(i)
            sol.E_pot.append(w)
            next_energy += energy_interval
        while pending and abs(t - pending[0]) < 1e-12:
            centre = np.cbrt(0.5 * (r[1:] ** 3 + r[:-1] ** 3))
            sol.profiles[pending.pop(0)] = {
                "r": centre, "rho": rho, "v": 0.5 * (u[1:] + u[:-1]), "u": e.copy(), "P": P,
                "A": P / rho ** gamma, "m": 0.5 * (m_edge[1:] + m_edge[:-1])}
        if t >= t_end - 1e-12:
            break
        # Courant condition with the viscous signal speed, growth limited to 20 % a step
        du = np.abs(np.minimum(np.diff(u), 0.0))
        dt = cfl * float(np.min(np.diff(r) / (cs + 2.0 * c_quadratic * du)))
        if dt_prev > 0.0:
            dt = min(dt, 1.2 * dt_prev)
        t_next = min(tt for tt in [t_end, next_energy] + pending[:1] if tt > t + 1e-12)
        if t + dt >= t_next - 1e-12 * t_next:
            dt = t_next - t
        elif t + 1.5 * dt > t_next:
            dt = 0.5 * (t_next - t)
        # predictor: forces at t
        outer, inner = forces(r, P + q)
        u1 = u + dt * node_force(outer, inner, r, r) / mu
        ubar = 0.5 * (u + u1)
        r1 = r + dt * ubar
        e1 = e + dt * heating(outer, inner, ubar)
        # correctors: forces at the half step; gravity with 1/(r^n r^{n+1}) so that its work
        # equals the change of W; the shells' heating equals minus the work of their forces
        # on the nodes (Caramana et al. 1998), so E_kin + E_int + W is conserved up to the
        # corrector's convergence
        for _ in range(correctors):
            r_h = 0.5 * (r + r1)
            _, P_h, q_h, _ = pressures(r_h, 0.5 * (u + u1), 0.5 * (e + e1))
            outer, inner = forces(r_h, P_h + q_h)
            u1 = u + dt * node_force(outer, inner, r, r1) / mu
            ubar = 0.5 * (u + u1)
            r1 = r + dt * ubar
            e1 = e + dt * heating(outer, inner, ubar)
        if np.any(np.diff(r1) <= 0.0) or np.any(e1 <= 0.0):
            raise RuntimeError(f"shells crossed or negative energy at t = {t}; lower cfl")
        r, u, e = r1, u1, e1
        t += dt
        dt_prev = dt
        steps += 1
    sol.steps = steps
    sol.times = np.array(sol.times)
    sol.E_kin = np.array(sol.E_kin)
    sol.E_int = np.array(sol.E_int)
    sol.E_pot = np.array(sol.E_pot)
    return sol


PROFILE_COLUMNS = ("r", "rho", "v", "P", "A", "m")


def write_reference(path, sol, t_profile=0.8, header="", every=1):
    """The profile at t_profile (every `every`-th shell, and the outermost) and the energy
    history as one text file (two blocks, each with its own '#' column line)."""
    prof = sol.profiles[t_profile]
    rows = list(range(0, prof["r"].size, every))
    if rows[-1] != prof["r"].size - 1:
        rows.append(prof["r"].size - 1)
    with open(path, "w") as f:
        f.write(f"# Evrard collapse, 1D Lagrangian reference (kestrel_py.evrard.solve) {header}\n")
        f.write("# G = M = R = 1, u0 = 0.05, gamma = 5/3; r: shell centre, m: its mass "
                "coordinate, A = P / rho^gamma\n")
        f.write(f"# profile at t = {t_profile}\n")
        f.write("# profile: " + " ".join(PROFILE_COLUMNS) + "\n")
        for i in rows:
            f.write(" ".join(f"{prof[k][i]:.6e}" for k in PROFILE_COLUMNS) + "\n")
        f.write("# energies: t E_kin E_int E_pot E_tot\n")
        for i in range(sol.times.size):
            f.write(f"{sol.times[i]:.6f} {sol.E_kin[i]:.8e} {sol.E_int[i]:.8e} "
                    f"{sol.E_pot[i]:.8e} {sol.E_tot[i]:.8e}\n")
    return path


def read_reference(path):
    """(profile dict with t and PROFILE_COLUMNS; energies dict t, E_kin, E_int, E_pot, E_tot)
    from a file written by write_reference."""
    blocks, names, current, t_profile = {}, {}, None, None
    with open(path) as f:
        for line in f:
            s = line.strip()
            if not s:
                continue
            if s.startswith("#"):
                words = s.lstrip("#").split()
                if words and words[0] in ("profile:", "energies:"):
                    current = words[0][:-1]
                    names[current] = words[1:]
                    blocks[current] = []
                elif len(words) >= 5 and words[:4] == ["profile", "at", "t", "="]:
                    t_profile = float(words[4])
                continue
            blocks[current].append([float(w) for w in s.split()])
    profile = {k: np.array(blocks["profile"])[:, i] for i, k in enumerate(names["profile"])}
    profile["t"] = t_profile
    energies = {k: np.array(blocks["energies"])[:, i] for i, k in enumerate(names["energies"])}
    return profile, energies


def main():
    import argparse
    p = argparse.ArgumentParser(description="Compute the 1D reference solution of the Evrard "
                                            "collapse and write it as a text file")
    p.add_argument("--shells", type=int, default=4000)
    p.add_argument("--every", type=int, default=2, help="write every n-th shell's profile")
    p.add_argument("--t-end", type=float, default=3.0)
    p.add_argument("--t-profile", type=float, default=0.8)
    p.add_argument("--cfl", type=float, default=0.2)
    p.add_argument("--output", "-o", default="evrard_reference.txt")
    args = p.parse_args()
    sol = solve(args.t_end, args.shells, (args.t_profile,), cfl=args.cfl)
    e = sol.E_tot
    write_reference(args.output, sol, args.t_profile,
                    f"({args.shells} shells, profile of 1 shell in {args.every}, "
                    f"cfl {args.cfl}, "
                    f"{sol.steps} steps, E_tot change {(e[-1] - e[0]) / abs(e[0]):+.2e})",
                    args.every)
    print(f"{args.output}: {args.shells} shells, {sol.steps} steps, E_tot {e[0]:.6f} -> "
          f"{e[-1]:.6f} ({(e[-1] - e[0]) / abs(e[0]):+.2e}); max E_int {sol.E_int.max():.4f} at "
          f"t = {sol.times[np.argmax(sol.E_int)]:.2f}")


if __name__ == "__main__":
    main()
