"""The shared-boundary bias (DESIGN §3) measured where it is pure bond counting.

A frame through atom centres makes the RVE a tile whose boundary atoms are
shared with the neighbouring tiles: the closed fcc cube of n cells has n + 1
atomic planes per direction where the periodic cell has n. With nearest-
neighbour bonds only (:data:`~rvelab.validate.materials.AL_MORSE_NN`, a Morse
bond on the lattice a0 = sqrt(2) r0, cut off between the first and second
shells) the affine state is an equilibrium under D and P (every bulk atom has
its full shell; the missing outer bonds of the surface atoms are carried by the
frame), so the stress is a bond count. For each of the 12 bond directions the
closed cube holds ``4 n^3 + 2 n^2`` bonds against ``4 n^3`` in the periodic cell
(per sublattice and direction the count is a product of (n + c_d) with
c_d in {0, 1}); hence, exactly,

    sigma_D = sigma_P = (1 + 1/(2n)) sigma_CB            (3D fcc; 2D square: 1 + 1/n).

The surplus is the bonds lying in the faces: each face plane holds 2 n^2 of a
direction's bonds and is counted by both tiles that share it. Weighting every
interaction between two atoms of one face by 1/2 (1/4 on an edge, DESIGN's
remedy) restores sigma_CB exactly for nearest neighbours. :func:`face_weighted_stress`
applies it in post-processing: the virial of each face's atoms alone (a pair
potential: exactly the interactions inside that face, evaluated by ASE's
calculator) is subtracted with weight 1/2 and each edge's added back with 1/4.

It does not carry over to longer range or many-body potentials: bonds of the
second and further shells cross the frame, and the tile misses their outer
parts (the closed cube lacks the atoms beyond it) - for the (1, 0, 0) shell the
face weighting over-corrects to 1 - 1/(2n) - and EAM densities of surface atoms
differ from the bulk. For the EAM RVE the bias is therefore measured
(:mod:`~rvelab.validate.cauchy_born`) and removed by extrapolation in 1/n.
"""

import time

import numpy as np

from rvelab.extras import require
from rvelab.validate.crystal_rve import CrystalRVE
from rvelab.validate.materials import AL_MORSE_NN, EV_A3_GPA
from rvelab.validate.references import cauchy_born_stress
from rvelab.validate.report import Row, Table
from rvelab.validate.study import LOAD_CASES

TOL = {"D": 1e-5, "P": 1e-4}  # P's links are softer (penalty 1e3): its frame is affine to ~1e-4 Å
CASES = ("uniaxial 1%", "shear 5%")


def bond_count_factor(n):
    """Closed-cube over periodic-cell bond count of nearest neighbours in fcc: 1 + 1/(2n)."""
    return 1.0 + 0.5 / n


def _cluster_virial(positions, calculator):
    """Virial sum r (x) f (eV) of ``positions`` as an isolated cluster under an ASE calculator."""
    Atoms = require("ase", "validation against ASE", "ase").Atoms

    x = np.asarray(positions, dtype=float)
    if len(x) < 2:
        return np.zeros((3, 3))
    size = np.ptp(x, axis=0).max() + 40.0
    atoms = Atoms(positions=x - x.min(axis=0) + 20.0, cell=np.eye(3) * size, pbc=False)
    atoms.calc = calculator
    return -atoms.get_stress(voigt=False) * atoms.get_volume()


def face_weighted_stress(sigma, volume, positions, reference, calculator, tol=1e-6):
    """Stress with interactions inside a frame face weighted 1/2 (1/4 on an edge), pair potentials.

    Parameters
    ----------
    sigma : (3, 3) array
        Homogenized stress of the fix (static: minus the virial of all interactions over |v|).
    volume : float
        |v| of the fix.
    positions, reference : (N, 3) arrays
        Current and reference (lattice) positions of the RVE's atoms.
    calculator : ase calculator
        The same pair potential (a pair potential only: the virial of a face's atoms alone
        is then exactly the interactions inside that face).
    """
    ref = np.asarray(reference, dtype=float)
    lo, hi = ref.min(axis=0), ref.max(axis=0)
    planes = [(d, np.abs(ref[:, d] - v) < tol) for d in range(3) for v in (lo[d], hi[d])]
    w = np.zeros((3, 3))
    for _, on in planes:
        w += 0.5 * _cluster_virial(positions[on], calculator)
    for a in range(len(planes)):
        for b in range(a + 1, len(planes)):
            if planes[a][0] != planes[b][0]:
                on = planes[a][1] & planes[b][1]
                w -= 0.25 * _cluster_virial(positions[on], calculator)
    return np.asarray(sigma) + w / volume


def run(quick=True, log=None):
    """Table: the bias factor of D and P against 1 + 1/(2n), and the face-weighted stress."""
    t0 = time.perf_counter()
    m = AL_MORSE_NN
    table = Table("shared_boundary", "2b. Shared-boundary bias with nearest-neighbour Morse bonds: "
                                     "sigma / sigma_CB = 1 + 1/(2n)")
    sizes = (3, 4) if quick else (4, 6, 8)
    calc = m.calculator()
    for kind in ("D", "P", "S"):
        for n in sizes:
            with CrystalRVE(n, kind, material=m) as rve:
                rve.relax(np.eye(3))
                for case in CASES:
                    rec = rve.relax(LOAD_CASES[case])
                    ref = cauchy_born_stress(m, rec.F_frame)
                    c = np.unravel_index(np.abs(ref).argmax(), ref.shape)
                    label = f"{kind} n={n} {case}: sigma_{c[0] + 1}{c[1] + 1} / sigma_CB - 1"
                    factor = rec.sigma[c] / ref[c] - 1.0
                    if kind == "S":
                        table.add(Row.info(label, factor, 0.5 / n, note="S relaxes its faces: no bond count"))
                        continue
                    err = float(np.abs(rec.sigma - bond_count_factor(n) * ref).max() / np.abs(ref).max())
                    table.add(Row(label, factor, 0.5 / n, err, TOL[kind], err <= TOL[kind], "",
                                  "error: max|sigma - (1 + 1/2n) sigma_CB| / max|sigma_CB|"))
                    sw = face_weighted_stress(rec.sigma, rec.volume, rve.positions(), rve.rve.positions, calc)
                    table.add(Row.normwise(f"{kind} n={n} {case}: face-weighted stress vs sigma_CB",
                                           sw * EV_A3_GPA, ref * EV_A3_GPA, TOL[kind], "GPa",
                                           "in-face interactions x 1/2, edge x 1/4"))
            if log:
                log(f"  nearest-neighbour Morse {kind} n = {n} done")
    table.wall = time.perf_counter() - t0
    return table
