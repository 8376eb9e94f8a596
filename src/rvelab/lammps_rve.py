"""One LAMMPS instance with its RVE(s) under one frame constraint: the public RVE object.

:class:`LammpsRVE` is what the scene driver, the FE² farm, the validation,
the benchmarks and ``rvelab demo`` drive. It owns the instance and writes its
setup (units, atom style, box, the data or restart file, the interactions,
the time step, the neighbour list) and the fix line of the constraint; F̄
goes in (one for all RVEs, or K), relaxation, minimisation or sampling
advance it, and the homogenized outputs come out by name.

Its contract follows ASE's calculator: :attr:`implemented_properties` names
what :meth:`get_property` returns, and results are computed only when the
state changed since they were last read. Every call that can change the
state (F̄, a run, a minimisation, any LAMMPS command through :meth:`command`,
new positions) marks the results stale; a granular RVE's contact history is
part of that state, so nothing is cached across a run.

Example
-------
>>> from rvelab import LammpsRVE, build                     # doctest: +SKIP
>>> rve = build.fcc_cube(4, 3.615, mass=63.546); rve.write("cu")
>>> with LammpsRVE("D", "cu/rve.frame", data="cu/rve.data", units="metal",
...                interactions=["pair_style eam/alloy",
...                              "pair_coeff * * Cu_mishin1.eam.alloy Cu"],
...                penalty=[50.0]) as sim:
...     sim.set_F(np.diag([0.99, 1, 1]))
...     sim.minimize(ftol=1e-8)
...     sim.get_property("sigma")            # (3, 3), eV/Å^3
"""

import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rvelab.engine import OwnsLammps, commands, gather_by_id, lammps_instance, scatter_by_id
from rvelab.errors import SetupError, StabilityError
from rvelab.signals import check_interrupt
from rvelab.library import min_det, output_array, penalty_modes, rve_count, set_F
from rvelab.outputs import RVEOutputs

#: the LAMMPS fix style of each constraint
#: commands that declare fixes, computes and output without changing what a restart file holds
DECLARATIONS = {"fix", "unfix", "compute", "uncompute", "fix_modify", "compute_modify", "thermo", "thermo_style",
                "thermo_modify", "variable", "neighbor", "neigh_modify", "comm_modify"}

STYLES = {"D": "rve/linear", "P": "rve/periodic", "S": "rve/traction"}


@dataclass(frozen=True)
class StabilityLimit:
    """One penalty mode of the stability guard, at time step ``timestep``.

    ``omega^2 = eps * lam``; an explicit step is stable for ``omega dt < limit``: 2, or
    less under Cundall's damping (:func:`rvelab.stability.stable_omega_dt`).
    ``eps`` is the fix's penalty (None if the fix will choose it at its first
    run, for ``omega dt = 0.5`` of the stiffest mode, which :attr:`eps_default`
    gives).
    """

    mode: str  # the guard's name of the mode
    rotational: bool  # eps_c (rotations) rather than eps_f
    lam: float  # omega^2 / eps
    eps: float  # the penalty now, or None
    timestep: float
    limit: float = 2.0  # the largest stable omega dt of the integrator and damping

    @property
    def eps_name(self):
        """``eps_c`` for a rotational mode, else ``eps_f``."""
        return "eps_c" if self.rotational else "eps_f"

    @property
    def largest_eps(self):
        """The largest stable penalty at :attr:`timestep`."""
        return (self.limit / self.timestep) ** 2 / self.lam

    @property
    def largest_timestep(self):
        """The largest stable time step for the penalty (NaN if it is still to be chosen)."""
        return self.limit / math.sqrt(self.eps * self.lam) if self.eps else float("nan")

    @property
    def omega_dt(self):
        """omega dt of the mode at the current penalty (NaN if it is still to be chosen)."""
        return math.sqrt(self.eps * self.lam) * self.timestep if self.eps else float("nan")

    @property
    def eps_default(self):
        """The penalty the fix chooses at this time step (omega dt = 0.5), were this its stiffest mode."""
        return (0.5 / self.timestep) ** 2 / self.lam


class LammpsRVE(OwnsLammps):
    """K RVEs (islands, one frame file) in one LAMMPS instance under one constraint.

    Parameters
    ----------
    constraint : {"D", "P", "S"}
        Linear displacements (``rve/linear``), periodic (``rve/periodic``) or
        uniform tractions (``rve/traction``).
    frame : path
        The frame file (:mod:`rvelab.frame`).
    data : path, optional
        LAMMPS data file of the RVE(s). Either ``data`` or ``restart``.
    restart : path, optional
        A LAMMPS restart file written by :meth:`write_restart` (positions,
        velocities, the fix's reference positions and F, a granular pair
        style's contact history). The fix is re-created with the same
        arguments; the restart restores its state. LAMMPS unpacks a granular
        contact history only at the setup of the first run, so until the
        instance has run, :meth:`write_restart` gives back this file (or,
        after commands that change the state, runs ``run 0`` first) instead
        of a file without the history.
    units : str
        LAMMPS unit style of a new instance (not used with ``restart``).
    granular : bool
        Granular particles (discs, spheres or ellipses, the kind the data file
        says: :mod:`rvelab.particle_kinds`) rather than atoms.
    interactions : list of str, or callable
        ``pair_style``/``pair_coeff`` lines, or ``f(lmp) -> lines`` called
        after the data file is read (e.g. for a stiffness from the radii). A
        granular restart brings its pair style back itself and only needs the
        restart fix-up (:func:`rvelab.models.granular_restart_fixup`);
        an atomic one gets these lines again.
    timestep : float, optional
        Time step (LAMMPS time units).
    neighbor : float, optional
        Neighbour skin (default 0.1 granular, 0.3 atomic), binned, rebuilt every step as needed.
    penalty : sequence of float
        ``eps_f [eps_c]`` of the fix (default: the fix chooses them from the time step).
    fix_options : str
        More keywords of the fix line (``rotate macro``, ``inertia yes``, ``min_det 1e-3`` ...).
    relax_free : float, optional
        Atomistic RVEs: minimise the cluster free (no constraint) to this force
        tolerance before the fix is created, and make that relaxed cluster the
        reference (F̄ = 1, stress-free): its frame is re-referenced
        (:func:`rvelab.builders.surface.rereferenced`) into ``reference_frame``.
    reference_frame : path, optional
        Where the re-referenced frame goes (default: next to ``frame``).
    counted_once : path or list of str, optional
        The builder's ``counted_once.lammps`` (or its commands): the neighbour lists leave out
        the pairs a periodic cut holds twice (:mod:`rvelab.builders.counted_once`; exact under D
        and exact P, not under S). Given again with a restart (LAMMPS does not store them).
    fix_id : str
        ID of the constraint fix.
    penalty_energy : bool
        Count the penalty energy in the potential energy (``fix_modify energy
        yes``: minimisation sees it, thermo ``pe`` includes it).
    threads, comm, log :
        OpenMP threads, MPI communicator and log file of the instance (:func:`rvelab.lammps_instance`).
    where : str
        Named in every error message (scene, constraint, ...).
    """

    implemented_properties = ("sigma", "P", "volume", "residual", "rotation", "penalty_energy",
                              "potential_energy", "kinetic_energy")

    def __init__(self, constraint, frame, *, data=None, restart=None, units="lj", granular=False,
                 interactions=(), timestep=None, neighbor=None, penalty=(), fix_options="", relax_free=None,
                 reference_frame=None, fix_id="C", penalty_energy=True, threads=1, comm=None, log=None, where=None,
                 counted_once=None):
        if constraint not in STYLES:
            raise SetupError(f"LammpsRVE: constraint must be one of D, P, S, got {constraint!r}")
        if (data is None) == (restart is None):
            raise SetupError("LammpsRVE: give exactly one of data (a new RVE) and restart (a continued one)")
        self.constraint, self.fix_id, self.granular = constraint, fix_id, bool(granular)
        self.where = where or f"RVE under {constraint}"
        self.frame = Path(frame)
        self._results = None
        self._F = None
        self._schemes = []  # relaxation schemes set up on this instance
        self.lmp = lammps_instance(threads=threads, comm=comm, log=log)
        try:
            self._setup(data, restart, units, interactions, timestep, neighbor, relax_free, reference_frame)
            if counted_once is not None:
                lines = counted_once if not isinstance(counted_once, (str, Path)) else [
                    ln for ln in Path(counted_once).read_text().splitlines() if ln.strip() and not ln.startswith("#")]
                self.command(list(lines), where=f"{self.where}, counted-once exclusions")
            fix = f"fix {fix_id} all {STYLES[constraint]} frame {self.frame}"
            if self.rereferenced:  # the relaxed surface moved the linked atoms off exact translates
                fix += " links any"
            if len(penalty):
                fix += " penalty " + " ".join(repr(float(v)) for v in penalty)
            if fix_options:
                fix += " " + fix_options.strip()
            self.command([fix] + ([f"fix_modify {fix_id} energy yes"] if penalty_energy else []))
            if self.dimension == 2:
                self.command("fix rvelab_2d all enforce2d")
        except Exception:
            self.close()
            raise
        # the restart file as read and its time step: while the instance has not stepped since, it is
        # still in that state (see write_restart); runs may come from relaxation schemes that call
        # LAMMPS directly, so the time step, not the commands seen here, tells whether it has run
        self._restored = Path(restart).read_bytes() if restart is not None else None
        self._restored_step = self.step if restart is not None else None
        self._changed_since_restart = False

    def _setup(self, data, restart, units, interactions, timestep, neighbor, relax_free, reference_frame):
        from rvelab.models import granular_restart_fixup
        from rvelab.particle_kinds import data_kind, read_data_commands, restart_kind

        if restart is not None:  # the atom map as a data file's instance has it (the restart header keeps it)
            self.command(["atom_modify map array", f"read_restart {restart}"])
            self.particles = restart_kind(self.lmp)
            if self.granular:
                self.command(granular_restart_fixup(self.particles))
            # thermo_temp was made with the instance, before read_restart set the dimension; the
            # dimension command would reset its extra degrees of freedom, read_restart does not:
            # in 2D temp and ke (ke = temp x dof) would differ from the uninterrupted run's
            self.command(f"compute_modify thermo_temp extra/dof {self.dimension}")
        else:
            from rvelab.frame import Frame

            d = Frame.read(self.frame).dimension
            self.particles = data_kind(data, default='sphere' if self.granular else 'atom')
            if self.granular == (self.particles == "atom"):
                raise SetupError(f"{self.where}: data file {data} holds {self.particles} particles, "
                                 f"not what a {'granular' if self.granular else 'crystal'} RVE reads")
            head, read = read_data_commands(self.particles, data)
            self.command([f"units {units}", f"dimension {d}"] + head +
                         [f"boundary s s {'p' if d == 2 else 's'}"] + read)
        if restart is None or not self.granular:
            self.command(interactions(self.lmp) if callable(interactions) else list(interactions))
        lines = []
        if timestep is not None:
            lines.append(f"timestep {float(timestep)!r}")
        skin = neighbor if neighbor is not None else (0.1 if self.granular else 0.3)
        lines += [f"neighbor {float(skin)!r} bin", "neigh_modify every 1 delay 0 check yes"]
        self.command(lines)
        # a freely relaxed reference (now, or before the restart): its links are no exact translates
        self.rereferenced = relax_free is not None
        if self.rereferenced and restart is None:
            self.command([f"minimize 0 {float(relax_free)!r} 5000 50000", "reset_timestep 0"],
                         where=f"{self.where}, free relaxation of the reference")
            self.frame = self._rereference(Path(reference_frame or self.frame.with_name("reference.frame")))

    def _rereference(self, path):
        """Frame file with the area vectors and volume of the current (relaxed) positions."""
        from rvelab.builders.surface import rereferenced
        from rvelab.frame import Frame

        x = self.positions()
        if self.lmp.extract_setting("world_rank") == 0:
            rereferenced(Frame.read(self.frame), x).write(path)
        return path

    # -- the instance ---------------------------------------------------------------
    @property
    def dimension(self):
        """2 or 3."""
        return int(self.lmp.extract_setting("dimension"))

    @property
    def natoms(self):
        """Atoms of all RVEs of the instance."""
        return int(self.lmp.get_natoms())

    @property
    def count(self):
        """Number of RVEs K of the fix."""
        return rve_count(self.lmp, self.fix_id)

    @property
    def min_det(self):
        """The smallest det F the fix accepts (keyword ``min_det``)."""
        return min_det(self.lmp, self.fix_id)

    @property
    def nktv2p(self):
        """Force/area -> the unit style's pressure unit (1 in lj, bar per eV/Å^3 in metal)."""
        return float(self.lmp.extract_global("nktv2p"))

    @property
    def timestep(self):
        """The instance's time step (LAMMPS time units)."""
        return float(self.lmp.extract_global("dt"))

    @property
    def step(self):
        """The current LAMMPS time step number."""
        return int(self.lmp.extract_global("ntimestep"))

    def command(self, lines, where=None):
        """Run LAMMPS commands on the instance (the results become stale).

        A safe point of a run: a signal received earlier is honoured here
        (:func:`rvelab.signals.check_interrupt`).
        """
        check_interrupt()
        self._results = None
        self._note_restart_state(lines)
        commands(self.lmp, lines, where=where or self.where)

    def _note_restart_state(self, lines):
        """Note a command that may change an instance read from a restart file (anything but declarations)."""
        if getattr(self, "_restored", None) is None:
            return
        text = "\n".join([lines] if isinstance(lines, str) else list(lines))
        words = {ln.split()[0] for ln in text.splitlines() if ln.split() and not ln.lstrip().startswith("#")}
        if words - DECLARATIONS:
            self._changed_since_restart = True

    # -- F in -----------------------------------------------------------------------
    def set_F(self, F, first=0):
        """Deformation gradient(s): one (3, 3) for every RVE from ``first`` on, or (n, 3, 3).

        Takes effect at the start of the next run or minimisation (the fix maps
        the atoms affinely then, ``remap yes``). A refused F (det F below the
        fix's min_det, a non-planar F in 2D) raises :class:`SetupError` and
        changes no RVE's F.
        """
        F = np.asarray(F, dtype=float)
        set_F(self.lmp, self.fix_id, F, first)
        self._changed_since_restart = True  # the restart file holds the old F
        k = self.count
        if self._F is None:
            self._F = np.broadcast_to(np.eye(3), (k, 3, 3)).copy()
        self._F[first:] = F if F.ndim == 3 else np.broadcast_to(F, (k - first, 3, 3))
        self._results = None

    @property
    def F(self):
        """The deformation gradients (K, 3, 3) set through :meth:`set_F` (identity before)."""
        if self._F is None:
            return np.broadcast_to(np.eye(3), (self.count, 3, 3)).copy()
        return self._F.copy()

    # -- advance --------------------------------------------------------------------
    def run(self, steps, pre=True):
        """``run steps`` (``pre no`` skips the setup of a run that continues the last one)."""
        self.command(f"run {int(steps)}{'' if pre else ' pre no'} post no")

    def minimize(self, etol=0.0, ftol=1e-8, maxiter=5000, maxeval=None):
        """Energy minimisation (potential + penalty energy); returns the iterations done."""
        s0 = self.step
        maxeval = 10 * int(maxiter) if maxeval is None else int(maxeval)
        self.command(f"minimize {float(etol)!r} {float(ftol)!r} {int(maxiter)} {maxeval}")
        return self.step - s0

    def use(self, scheme):
        """Add the fixes and computes of a relaxation ``scheme`` (once per scheme and instance)."""
        if not any(s is scheme for s in self._schemes):
            scheme.setup(self.lmp)
            self._schemes.append(scheme)
        self._results = None

    def relax(self, scheme):
        """Relax with ``scheme`` (e.g. :class:`rvelab.relax.QuasiStatic`); returns its result.

        The scheme's fixes are added on its first use on this instance (:meth:`use`).
        """
        self.use(scheme)
        try:
            return scheme.relax(self.lmp)
        finally:
            self._results = None

    def sample(self, n_relax, n_avg, every=10, **options):
        """Relax, then time-average every RVE's outputs (:func:`rvelab.sampling.sample_load_step`)."""
        from rvelab.sampling import sample_load_step

        self._results = None
        try:
            return sample_load_step(self.lmp, self.fix_id, n_relax, n_avg, every, **options)
        finally:
            self._results = None

    # -- outputs out ----------------------------------------------------------------
    def outputs(self):
        """:class:`RVEOutputs` of all K RVEs (leading axis K), LAMMPS units; computed once per state."""
        if self._results is None:
            self._results = RVEOutputs.from_array(output_array(self.lmp, self.fix_id))
        return self._results

    def output(self, rve=0):
        """:class:`RVEOutputs` of RVE ``rve`` (0-based)."""
        o = self.outputs()
        return RVEOutputs(sigma=o.sigma[rve], P=o.P[rve], volume=float(o.volume[rve]),
                          residual=float(o.residual[rve]), rotation=float(o.rotation[rve]),
                          energy=float(o.energy[rve]), multiplier=o.multiplier[rve])

    def get_property(self, name, rve=0):
        """One of :attr:`implemented_properties` (stresses in force/area); energies are of the instance."""
        if name not in self.implemented_properties:
            raise SetupError(f"LammpsRVE: property {name!r} is not one of {', '.join(self.implemented_properties)}")
        if name == "potential_energy":
            return float(self.lmp.get_thermo("pe"))
        if name == "kinetic_energy":
            return float(self.lmp.get_thermo("ke"))
        o = self.output(rve)
        return o.energy if name == "penalty_energy" else getattr(o, name)

    def positions(self):
        """(N, 3) current positions by tag, the same on every rank."""
        return gather_by_id(self.lmp, "x", 3)

    def set_positions(self, x):
        """Move the atoms to ``x`` (N, 3), by tag."""
        scatter_by_id(self.lmp, "x", x)
        self._results = None

    def mean_radius(self):
        """Mean particle radius (granular RVEs)."""
        return float(gather_by_id(self.lmp, "radius").mean())

    # -- restart --------------------------------------------------------------------
    def write_restart(self, path):
        """Write a LAMMPS restart file that :class:`LammpsRVE` (``restart=path``) continues from.

        An instance read from a restart file that has not run since holds its
        contact history unpacked only at a run's setup; LAMMPS would write the
        file without it (the history then restarts from zero). It gives back
        the file it was read from, or runs ``run 0`` first if commands or
        :meth:`set_F` changed it.
        """
        if self._restored is not None and self.step != self._restored_step:
            self._restored = None  # it has run: its setup unpacked the history, which LAMMPS now writes
        if self._restored is not None and not self._changed_since_restart:
            Path(path).write_bytes(self._restored)
            return
        if self._restored is not None:
            self.command("run 0 post no")
        commands(self.lmp, f"write_restart {path}", where=self.where)

    def restart_bytes(self, directory=None):
        """The restart file as bytes (written to a temporary file in ``directory``, then removed)."""
        fd, name = tempfile.mkstemp(suffix=".restart", dir=directory)
        os.close(fd)
        try:
            self.write_restart(name)
            return Path(name).read_bytes()
        finally:
            os.unlink(name)

    # -- stability ------------------------------------------------------------------
    def stability_limits(self, timestep=None, limit=2.0):
        """The guard's penalty modes as :class:`StabilityLimit` at ``timestep`` (default: the instance's),
        stable for ``omega dt < limit`` (2; under Cundall's damping :func:`rvelab.stability.stable_omega_dt`)."""
        modes, eps_f, eps_c = penalty_modes(self.lmp, self.fix_id)
        dt = self.timestep if timestep is None else float(timestep)
        return [StabilityLimit(name, rot, lam, eps_c if rot else eps_f, dt, limit) for name, lam, rot in modes]

    def check_stability(self, timestep=None, limit=2.0):
        """Raise :class:`StabilityError` if a penalty mode is unstable at ``timestep`` (as the fix's guard
        would for ``limit`` 2; pass :func:`rvelab.stability.stable_omega_dt` when Cundall's damping runs)."""
        bad = [m for m in self.stability_limits(timestep, limit) if m.eps and not m.omega_dt < limit]
        if bad:
            raise StabilityError(f"{self.where}: " + "; ".join(
                f"{m.mode}: omega dt = {m.omega_dt:.4g} >= {limit:.4g} at dt {m.timestep:.6g}; the largest stable "
                f"{m.eps_name} is {m.largest_eps:.6g}, the largest stable dt {m.largest_timestep:.6g}"
                for m in bad))
