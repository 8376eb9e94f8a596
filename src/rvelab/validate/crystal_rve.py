"""A perfect fcc crystal RVE in LAMMPS under one frame constraint, relaxed at 0 K.

The RVE is :func:`rvelab.build.fcc_cube` (n^3 cells including the far faces,
frame = the surface atoms) written to a work directory and read into a
shrink-wrapped box. Its reference configuration X is the perfect lattice
(the frame at the lattice sites), not a relaxed cluster. Each
:meth:`CrystalRVE.relax` sets F (``fix_modify ID F``; the fix remaps all atoms
affinely at the next minimize) and minimises the potential plus penalty energy
(``fix_modify ID energy yes``) with conjugate gradients until the 2-norm of the
force vector is below ``ftol``.
"""

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rvelab.build import fcc_cube
from rvelab.errors import ConvergenceError, SetupError
from rvelab.lammps_rve import STYLES, LammpsRVE
from rvelab.stability import check_deformation
from rvelab.validate.materials import CU_MISHIN

#: Penalties of the quasi-static validation runs (metal units): D and P in eV/Å^2, S in eV/Å^6.
#: Stiff enough that the frame's mean deformation departs from F by < 1e-5; the
#: remaining departure is measured (:attr:`Record.F_frame`) and used by the references.
PENALTY = {"D": 1e4, "P": 1e3, "S": 1.0}

#: An atom this far (Å) from the affine image of the relaxed reference has rearranged (slip, or
#: surface atoms hopping at the free edges under S); elastic relaxations of the fcc Cu RVEs stay below 0.06 Å.
SLIP = 0.5

#: restarts of a minimization that stops above ftol
RESTARTS = 3


@dataclass
class Record:
    """One relaxed state of a :class:`CrystalRVE` (metal units, stresses in eV/Å^3)."""

    F: np.ndarray  # (3, 3) prescribed deformation gradient
    sigma: np.ndarray  # (3, 3) homogenized Cauchy stress of the fix
    F_frame: np.ndarray  # (3, 3) mean deformation of the frame surface, sum (x_q - O) (x) A_q / |V|
    volume: float  # current volume |v| of the fix, Å^3
    residual: float  # constraint residual of the fix (column 20)
    energy: float  # potential energy including the penalty energy, eV
    penalty_energy: float  # eV
    iterations: int  # minimizer iterations
    fnorm: float  # final force 2-norm, eV/Å
    wall: float  # seconds
    nonaffine: np.ndarray = None  # (N,) distance of each atom from O + F (x_ref - O), Å
    converged: bool = True  # the minimizer reached ftol
    F_core: np.ndarray = None  # (3, 3) least-squares deformation of the interior atoms from the relaxed reference

    def slipped(self, threshold=SLIP):
        """Number of atoms farther than ``threshold`` (Å) from the affine image of the relaxed reference."""
        return int(np.count_nonzero(self.nonaffine > threshold)) if self.nonaffine is not None else 0


class CrystalRVE:
    """fcc crystal RVE of ``n``^3 cells under constraint ``kind`` (``"D"``, ``"P"`` or ``"S"``).

    Parameters
    ----------
    n : int
        Unit cells per edge.
    kind : str
        ``"D"`` (rve/linear), ``"P"`` (rve/periodic) or ``"S"`` (rve/traction).
    material : EAMMaterial
        Potential and lattice (default Cu, Mishin 2001).
    a : float, optional
        Lattice constant of the reference lattice, Å (default ``material.a0``).
    penalty : float, optional
        Penalty of the fix (default :data:`PENALTY`).
    ftol : float
        Force 2-norm tolerance of the minimizer, eV/Å.
    maxiter : int
        Iteration cap; not converging raises :class:`ConvergenceError`.
    workdir : path, optional
        Where the RVE files go (default: a fresh temporary directory).
    threads : int
        OpenMP threads of the LAMMPS instance.
    extra : str
        More keywords of the fix line (``min_det 0``, ...).
    log : str, optional
        LAMMPS log file of the instance (default: none).
    surface_density : bool
        The thesis's surface-density correction (8.21-8.22): the frame atoms become the surface
        element of an ``eam/fs`` table (:mod:`rvelab.potentials.surface`; EAM materials only).
    enforce : str
        ``"penalty"`` (the thesis) or ``"exact"`` (projection, no penalty: doc/exact_constraints.md).
    counted_once : bool
        Leave out of the neighbour lists the pairs the closed cube holds twice (its + faces'
        in-face pairs, :mod:`rvelab.builders.counted_once`).

    Examples
    --------
    >>> with CrystalRVE(4, "P") as rve:                # doctest: +SKIP
    ...     s0 = rve.relax(np.eye(3)).sigma
    ...     s1 = rve.relax(np.diag([1.01, 1, 1])).sigma
    """

    def __init__(self, n, kind, material=CU_MISHIN, a=None, penalty=None, ftol=1e-8, maxiter=100000,
                 workdir=None, threads=1, extra="", log=None, surface_density=False, enforce="penalty",
                 counted_once=False):
        if kind not in STYLES:
            raise SetupError(f"CrystalRVE: kind must be one of {sorted(STYLES)}, got {kind!r}")
        self.n, self.kind, self.material = int(n), kind, material
        self.a = float(material.a0 if a is None else a)
        if enforce not in ("penalty", "exact"):
            raise SetupError(f"CrystalRVE: enforce must be penalty or exact, got {enforce!r}")
        self.enforce = enforce
        self.penalty = None if enforce == "exact" else PENALTY[kind] if penalty is None else float(penalty)
        self.ftol, self.maxiter = float(ftol), int(maxiter)
        self.rve = fcc_cube(self.n, self.a, mass=material.mass)
        self.workdir = Path(workdir or tempfile.mkdtemp(prefix=f"rvelab-{kind}{n}-"))
        self.rve.write(self.workdir)
        fr = self.rve.frame
        interactions = material.pair_commands().splitlines()
        if surface_density:
            from rvelab.builders.write import write_data
            from rvelab.potentials.surface import surface_table

            write_data(self.rve, self.workdir / "rve.data", surface_type=True)
            surface = np.isin(np.arange(1, self.rve.natoms + 1), fr.tags)
            path, self.surface_factor, symbol = surface_table(
                {"style": "eam/alloy", "file": material.file, "elements": [material.element]},
                self.rve.positions, surface, where=f"CrystalRVE({self.n}, {kind})")
            interactions = ["pair_style eam/fs", f"pair_coeff * * {path} {symbol} {symbol}_s"]
        self._frame_idx = np.asarray(fr.tags) - 1
        self._area = np.asarray(fr.area)
        self._origin = np.asarray(fr.rves[0].origin)
        self._volume0 = float(fr.rves[0].volume)
        X = self.rve.positions
        lo, hi = X.min(axis=0), X.max(axis=0)
        # interior: farther than one lattice constant from every face
        self._core = np.all((X > lo + 1.01 * self.a) & (X < hi - 1.01 * self.a), axis=1)
        self.sim = LammpsRVE(kind, self.workdir / "rve.frame", data=self.workdir / "rve.data", units="metal",
                             interactions=interactions, timestep=1e-5, neighbor=1.0,
                             penalty=[] if self.penalty is None else [self.penalty],
                             fix_options=f"{extra} enforce {enforce}".strip(), threads=threads, log=log,
                             where=f"CrystalRVE({self.n}, {kind})",
                             counted_once=self.workdir / "counted_once.lammps" if counted_once else None)
        self.sim.command(["thermo_style custom step pe fnorm f_C", "min_style cg",
                          "min_modify dmax 0.05 line quadratic"])
        self._x_ref = None

    @property
    def lmp(self):
        """The LAMMPS instance (None once closed)."""
        return self.sim.lmp

    def close(self):
        self.sim.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @property
    def natoms(self):
        return self.rve.natoms

    def positions(self):
        """(N, 3) current positions by tag."""
        return self.sim.positions()

    def frame_F(self):
        """Mean deformation gradient of the frame surface, (1/|V|) sum_q (x_q - O) (x) A_q."""
        return self._frame_F(self.positions())

    def _frame_F(self, x):
        x = x[self._frame_idx] - self._origin
        return x.T @ self._area / self._volume0

    def _core_F(self, x):
        """Least-squares F of x = c + F x_ref over the interior atoms (identity without an interior)."""
        if self._core.sum() < 4:
            return np.eye(3)
        xr = self._x_ref[self._core]
        sol, *_ = np.linalg.lstsq(np.c_[xr, np.ones(len(xr))], x[self._core], rcond=None)
        return sol[:3].T

    def relax(self, F, from_reference=True, strict=True, check=True):
        """Set F, minimise, and return the :class:`Record` of the relaxed state.

        The first call relaxes the reference state (give F = I) and keeps it.
        Later calls start from that relaxed reference mapped affinely to F
        (``from_reference=True``, so every F is reached along the straight
        path from I and the results do not depend on the order of the calls),
        or from the current state mapped from the current F to the new one
        (``from_reference=False``, a load path in steps). A minimization that
        stops above ``ftol`` is restarted up to :data:`RESTARTS` times; then it
        raises :class:`ConvergenceError`, or with ``strict=False`` returns its
        record with ``converged = False``. With
        ``check=True`` an F beyond :func:`rvelab.stability.check_deformation`'s
        limits is refused before it reaches the fix.
        """
        F = np.asarray(F, dtype=float)
        where = f"CrystalRVE({self.n}, {self.kind}) at F = {F.ravel().round(6).tolist()}"
        if check:
            check_deformation(F, where=where)
        sim = self.sim
        t0, s0 = time.perf_counter(), sim.step
        if from_reference and self._x_ref is not None:
            # back to F = I (the remap happens at this run 0), then the saved relaxed reference
            sim.set_F(np.eye(3))
            sim.command("run 0 post no", where=where)
            sim.set_positions(self._x_ref)
        sim.set_F(F)
        for _ in range(RESTARTS + 1):
            # CG's line search can stall above ftol (large RVEs, stiff penalties); a restart
            # from the current state resumes it
            sim.minimize(0.0, self.ftol, self.maxiter, 10 * self.maxiter)
            fnorm = float(self.lmp.get_thermo("fnorm"))
            if fnorm <= self.ftol:
                break
        its = sim.step - s0
        if fnorm > self.ftol and strict:
            raise ConvergenceError(f"{where}: minimizer stopped after {its} iterations at force "
                                   f"norm {fnorm:.3e} eV/Å > ftol {self.ftol:.1e}")
        o = sim.output(0)
        x = self.positions()
        if self._x_ref is None:
            self._x_ref = x
        affine = self._origin + (self._x_ref - self._origin) @ F.T
        return Record(F=F.copy(), sigma=o.sigma.copy(), F_frame=self._frame_F(x), volume=o.volume,
                      residual=o.residual, energy=float(self.lmp.get_thermo("pe")), penalty_energy=o.energy,
                      iterations=int(its), fnorm=fnorm, wall=time.perf_counter() - t0,
                      nonaffine=np.linalg.norm(x - affine, axis=1), converged=fnorm <= self.ftol,
                      F_core=self._core_F(x))
