"""Fracture of a 2D Lennard-Jones triangular lattice with an elliptical void under S (thesis 10.2.4).

The thesis's Al-like LJ (eps 0.25 eV, sigma 3.03511 Å, m 27, r_c 2.5 sigma) on a
20 x 22 patch (469 atoms; the thesis has 2910) at its equilibrium spacing, an
elliptical void of diameters l/8 x l/16 centred at (0.6 l, 0.55 l), loaded as
in the thesis to F11 = 1.25, F22 = 0.975 in 50 steps, each step remapped and
followed by 400 MD steps of 2 fs at 10 K (Langevin), the stress (with inertia)
averaged over the second half of each step. Pass: no atom is lost; sigma11
rises, peaks and drops to less than half its peak (the crack); the broken
bonds form a band across the whole patch through the void; and the void
weakens the patch (the intact patch peaks at a larger stretch).
"""

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.spatial import cKDTree

import rvelab
from rvelab.builders.lattice2d import triangular_lattice
from rvelab.validate.materials import AL_LJ_2D

NX, NY, STEPS, PER_STEP = 20, 22, 50, 400


def equilibrium_spacing(m=AL_LJ_2D):
    """Nearest-neighbour distance of the infinite 2D triangular LJ lattice with the cutoff."""
    i, j = np.meshgrid(np.arange(-8, 9), np.arange(-8, 9))

    def energy(a):
        r = np.hypot(a * (i + 0.5 * j), a * j * np.sqrt(3) / 2).ravel()
        r = r[(r > 0) & (r < m.cutoff * m.sigma)]
        return 0.5 * np.sum(4 * m.epsilon * ((m.sigma / r) ** 12 - (m.sigma / r) ** 6))

    return minimize_scalar(energy, bounds=(0.9 * m.sigma, 1.2 * m.sigma), method="bounded",
                           options={"xatol": 1e-10}).x


def load(tmp_path, void):
    a = equilibrium_spacing()
    l = NX * a
    rve = triangular_lattice(NX, NY, a, void=(0.6 * l, 0.55 * l, l / 16, l / 32) if void else None,
                             mass=AL_LJ_2D.mass)
    rve.write(tmp_path)
    lmp = rvelab.lammps_instance()
    try:
        lmp.commands_string(f"""
            units metal
            dimension 2
            atom_style atomic
            atom_modify map array
            boundary s s p
            read_data {tmp_path / 'rve.data'}
            {AL_LJ_2D.pair_commands()}
            neighbor 1.0 bin
            timestep 0.002
            fix C all rve/traction frame {tmp_path / 'rve.frame'} inertia yes
            fix_modify C energy yes
            fix E all enforce2d
            minimize 0 1e-6 20000 200000
            velocity all create 20 4928 mom yes rot yes dist gaussian
            fix I all nve
            fix L all langevin 10 10 0.2 8812
            fix A all ave/time 1 {PER_STEP // 2} {PER_STEP} f_C[1] f_C[5] f_C[20]
            run {PER_STEP} post no
        """)
        rows = []
        for k in range(1, STEPS + 1):
            f = np.diag([1 + 0.25 * k / STEPS, 1 - 0.025 * k / STEPS, 1.0])
            lmp.command("fix_modify C F " + " ".join(repr(float(v)) for v in f.ravel()))
            lmp.command(f"run {PER_STEP} post no")
            assert lmp.get_natoms() == rve.natoms
            rows.append([f[0, 0]] + [lmp.extract_fix("A", 0, 1, i) for i in range(3)])
        n = rve.natoms
        x = np.ctypeslib.as_array(lmp.gather_atoms("x", 1, 3), shape=(3 * n,)).reshape(n, 3)[:, :2]
    finally:
        lmp.close()
    return a, rve, np.array(rows), x


def test_void_cracks_under_traction(tmp_path):
    a, rve, rows, x = load(tmp_path, void=True)
    f11, s11, residual = rows[:, 0], rows[:, 1], rows[:, 3]
    assert np.all(np.isfinite(rows))
    peak = int(np.argmax(s11))
    assert s11[peak] > 0 and 1.03 < f11[peak] < 1.2
    assert s11[-1] < 0.5 * s11[peak]  # the visible drop
    assert residual.max() < 1e-3  # the traction constraint held throughout
    # broken bonds: reference neighbours now more than twice as far apart
    ref = rve.positions[:, :2]
    pairs = cKDTree(ref).query_pairs(1.2 * a, output_type="ndarray")
    broken = pairs[np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1) > 2.0 * a]
    mid = 0.5 * (ref[broken[:, 0]] + ref[broken[:, 1]])
    l, h = NX * a, NY * a * np.sqrt(3) / 2
    cx = rve.info["void"]["centre"][0]
    assert len(broken) >= NY  # at least one bond per row: a crack across the patch
    assert np.mean(np.abs(mid[:, 0] - cx) < l / 4) > 0.8  # through the void, across the load
    assert mid[:, 1].min() < 0.2 * h and mid[:, 1].max() > 0.8 * h


def test_intact_patch_is_stronger(tmp_path):
    _, _, with_void, _ = load(tmp_path / "void", void=True)
    _, _, intact, _ = load(tmp_path / "intact", void=False)
    peak = lambda rows: rows[int(np.argmax(rows[:, 1])), 0]  # noqa: E731
    assert peak(intact) > peak(with_void)
    assert intact[:, 1].max() > with_void[:, 1].max()
