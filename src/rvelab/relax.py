"""Quasi-static relaxation of a granular RVE after a load increment.

Damped MD in chunks until the kinetic energy (translational and rotational)
has fallen to ``tol`` times its largest value in this load step,
``E_kin / E_kin,max <= tol`` (thesis 5.10 and the text after it), or until
``max_steps``. Two dampings, chosen per scene:

* ``thesis``: mass-proportional global damping C = alpha_g M with the schedule
  (4.54), alpha_g = alpha_g0 for n_r <= n_r0, then
  alpha_g0 + (n_r - n_r0)^2 / alpha_bar, integrated as the thesis does, by
  central differences with the damping implicit (4.52-4.53): ``fix rve/relax``
  of the plugin, on translations and rotations, stable for any alpha_g. The
  schedule is followed chunk by chunk (``fix_modify ID alpha``). With the
  thesis's Box 9 values (alpha_g0 = 20, n_r0 = 50, alpha_bar = 1) alpha_g
  passes 1e4 within 150 steps and motion freezes: the criterion is then met
  because the damping stops the particles, within some 700 steps, whether or
  not the packing is at static equilibrium. A smaller alpha_bar growth (larger
  alpha_bar) relaxes further per load step at more cost.
A load step with nothing to relax (the kinetic energy stays at round-off
level: E_kin,max below 1e-14 of the potential energy, or below 1e-24 per
particle) ends at once.

The implicit damping does not stop a motion once alpha_g dt/2 = c is large:
the velocity is multiplied by (1 - c)/(1 + c) per step, which tends to -1, so
it flips sign at nearly constant magnitude (trapezoidal damping is A-stable but
not L-stable), and every mode's amplitude falls by at most log((c + 1)/(c - 1))
per step. The kinetic energy left when the schedule gets there stays frozen.
A load step whose E_kin can no longer fall to tol E_kin,max even by that
largest decay over all its remaining steps up to max_steps ends then, not
converged and marked ``frozen`` (measured: spheres-4076 seed 2 under S, whose
load steps 0-2 froze within a few hundred steps at E_kin / E_kin,max = 0.03-1
and ran on to max_steps = 200 000).

* ``cundall``: Cundall's local non-viscous damping (``fix damping/cundall``)
  with the same coefficient on forces and torques.

The end of a load step (``criterion``):

* ``kinetic`` (the thesis's): E_kin / E_kin,max <= ``tol``;
* ``unbalanced`` (static equilibrium, as DEM codes such as YADE measure it): the
  unbalanced-force ratio, the mean resultant force on the bulk particles over the
  mean contact force (:meth:`QuasiStatic.unbalanced`), at most ``unbalanced_tol``
  (default 1e-3). The thesis's schedule damps the motion before the packing gets
  there (the ratio stays at 0.05-0.6 where it freezes): this criterion goes with
  ``cundall``, whose damping leaves the static state alone.

  A packing that has come apart has no load-bearing state to reach: its static
  stress is zero, and Cundall's damping, proportional to the force, does not
  stop a grain in free flight. Such a packing is a granular gas, and the ratio
  there only tells whether a chunk happened to end between collisions (16 000
  to 200 000 steps per load step for the 100-sphere cell under P). A load step
  therefore also ends once the bulk's mean coordination has stayed below
  ``gas_coordination`` (default 1: fewer contacts than grains, far below the 4
  of a jammed frictional packing in 3D, 3 in 2D) for :data:`GAS_CHUNKS` chunks in
  a row. It is then recorded as ``unjammed`` and not converged. 0 turns this off.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from rvelab.engine import commands

FIX = "rvelab_relax"

#: chunks in a row below gas_coordination before a load step ends as unjammed: a jammed packing
#: that opens for a moment after an increment closes again within a few chunks
GAS_CHUNKS = 20


def thesis_alpha(n, alpha_g0, n_r0, alpha_bar):
    """The global damping schedule (4.54) at relaxation step n."""
    return alpha_g0 if n <= n_r0 else alpha_g0 + (n - n_r0) ** 2 / alpha_bar


@dataclass
class RelaxResult:
    steps: int
    converged: bool
    kinetic_energy: float
    kinetic_energy_max: float
    history: list = field(default_factory=list)  # (relaxation step, E_kin) after each chunk
    unjammed: bool = False  # ended as a granular gas (criterion "unbalanced", gas_coordination)
    frozen: bool = False  # ended where the thesis's damping can no longer meet its criterion


class QuasiStatic:
    """Relaxation of one ``[relax]`` section on one LAMMPS instance.

    ``frame_tags``: the particles the constraint holds, left out of the unbalanced
    force (needed for :meth:`unbalanced` and ``criterion = "unbalanced"``).
    """

    def __init__(self, relax, timestep, seed=1, where="relax", frame_tags=None):
        self.p, self.dt, self.seed, self.where = relax, timestep, seed, where
        self._tail = None  # the schedule's largest decay left per step (_decay_left)
        self.frame_tags = None if frame_tags is None else [int(t) for t in frame_tags]

    def setup(self, lmp):
        """Integrator, kinetic-energy computes and (Cundall) damping.

        Ellipses (``atom_style bpm/sphere`` with ``d2_ellipse``): the rotational energy
        with their moment of inertia m (a^2 + b^2) / 4; only the thesis's integrator
        (``fix rve/relax``) turns their quaternions with that inertia.
        """
        from rvelab.errors import SetupError
        from rvelab.particle_kinds import restart_kind

        ellipses = restart_kind(lmp) == "ellipse"
        lines = ["compute rvelab_ke all ke"]
        if ellipses:
            lines += ["compute rvelab_wz all property/atom omegaz",
                      "variable rvelab_erot_atom atom 0.125*mass*(d2_ellipse[1]^2+d2_ellipse[2]^2)*c_rvelab_wz^2",
                      "compute rvelab_erot all reduce sum v_rvelab_erot_atom"]
            if self.p["method"] == "cundall":
                raise SetupError(f"{self.where}: [relax] method cundall integrates with fix nve/sphere, which "
                                 f"does not turn the ellipses' quaternions; use method = \"thesis\"")
        else:
            lines.append("compute rvelab_erot all erotate/sphere")
        if self.p["method"] == "cundall":
            g = float(self.p["cundall"])
            lines += ["fix rvelab_nve all nve/sphere", f"fix {FIX} all damping/cundall {g!r} {g!r}"]
        else:
            lines.append(f"fix {FIX} all rve/relax alpha {float(self.p['alpha_g0'])!r}")
        if self.frame_tags is not None:
            lines += _unbalanced_computes(self.frame_tags, "rve/ellipse/contacts" if ellipses
                                          else "pair/local force cutoff radius")
        commands(lmp, lines, where=self.where)

    def unbalanced(self, lmp):
        """(ratio, largest resultant on a bulk particle): the mean resultant force on the bulk
        particles over the mean contact force (normal force for ellipses, pair force for
        discs and spheres). All ranks get the same numbers. Without contacts the ratio is 0
        when the bulk carries no force (nothing to balance), else infinite."""
        if self.frame_tags is None:
            raise ValueError(f"{self.where}: the unbalanced force needs the frame's tags (QuasiStatic frame_tags)")
        mean_f, max_f = (lmp.extract_compute(f"rvelab_unb_{k}", 0, 0) for k in ("mean", "max"))
        contact = lmp.extract_compute("rvelab_unb_contact", 0, 0)
        if contact > 0:
            return mean_f / contact, max_f
        return (0.0 if mean_f == 0 else float("inf")), max_f

    def bulk_coordination(self, lmp):
        """Mean contacts per bulk particle (the frame left out, as in :meth:`unbalanced`)."""
        if self.frame_tags is None:
            raise ValueError(f"{self.where}: the bulk coordination needs the frame's tags (QuasiStatic frame_tags)")
        return float(lmp.extract_compute("rvelab_unb_z", 0, 0))

    def kinetic_energy(self, lmp):
        return lmp.extract_compute("rvelab_ke", 0, 0) + lmp.extract_compute("rvelab_erot", 0, 0)

    def relax(self, lmp):
        p = self.p
        kmax, n, history, gas = 0.0, 0, [], 0
        while n < p["max_steps"]:
            if p["method"] == "thesis":
                alpha = thesis_alpha(n, p["alpha_g0"], p["n_r0"], p["alpha_bar"])
                commands(lmp, f"fix_modify {FIX} alpha {alpha!r}", where=self.where)
            commands(lmp, f"run {p['chunk']} post no", where=self.where)
            n += p["chunk"]
            ke = self.kinetic_energy(lmp)
            kmax = max(kmax, ke)
            history.append((n, ke))
            # a configuration with nothing to relax moves at round-off level: compare
            # with the potential energy (pair and penalty) instead of its own maximum
            floor = max(1e-14 * abs(lmp.get_thermo("pe")), 1e-24) * lmp.get_natoms()
            if p["criterion"] == "unbalanced":
                done = self.unbalanced(lmp)[0] <= p["unbalanced_tol"]
                gas = gas + 1 if not done and self.bulk_coordination(lmp) < p["gas_coordination"] else 0
                if gas >= GAS_CHUNKS:
                    return RelaxResult(n, False, ke, kmax, history, unjammed=True)
            else:
                done = ke <= p["tol"] * kmax or kmax <= floor
                if not done and p["method"] == "thesis" and ke * math.exp(-self._decay_left(n)) > p["tol"] * kmax:
                    return RelaxResult(n, False, ke, kmax, history, frozen=True)
            if done:
                return RelaxResult(n, True, ke, kmax, history)
        return RelaxResult(n, False, ke, kmax, history)

    def _decay_left(self, n):
        """The largest fall of log E_kin the thesis's schedule allows after relaxation step ``n``, up to
        max_steps: 2 sum log((c + 1)/(c - 1)) over the steps left, c = alpha_g dt / 2 (inf while
        some step left has c <= 1, where a mode can decay at any rate)."""
        if self._tail is None:
            p = self.p
            # step m (1, 2, ...) runs at the alpha_g set before its chunk (relax: at the chunk's start)
            start = (np.arange(int(p["max_steps"])) // p["chunk"] * p["chunk"]).astype(float)
            c = 0.5 * self.dt * np.where(start <= p["n_r0"], p["alpha_g0"],
                                         p["alpha_g0"] + (start - p["n_r0"]) ** 2 / p["alpha_bar"])
            with np.errstate(divide="ignore", invalid="ignore"):
                rate = np.where(c > 1.0, 2.0 * np.log((c + 1.0) / (c - 1.0)), np.inf)
            # tail[k] = the sum over the steps after step k (k = 0 .. max_steps)
            self._tail = np.concatenate([np.cumsum(rate[::-1])[::-1], [0.0]])
        return float(self._tail[min(n, len(self._tail) - 1)])


def _unbalanced_computes(frame_tags, pair_compute):
    """Groups and computes of :meth:`QuasiStatic.unbalanced` (bulk = all but the frame)."""
    ids = " ".join(_ranges(sorted(frame_tags)))
    ellipses = pair_compute.startswith("rve/")
    column = "[4]" if ellipses else ""  # the ellipses' normal force, the pair force
    # contacts per particle: the ellipses' own compute (a bounding-circle overlap is not one), else contact/atom
    per_atom = "c_rvelab_unb_pairs" if ellipses else "c_rvelab_unb_cn"
    return [f"group rvelab_frame id {ids}" if ids else "group rvelab_frame empty",
            "group rvelab_bulk subtract all rvelab_frame",
            "variable rvelab_fmag atom sqrt(fx*fx+fy*fy+fz*fz)",
            "compute rvelab_unb_mean rvelab_bulk reduce ave v_rvelab_fmag",
            "compute rvelab_unb_max rvelab_bulk reduce max v_rvelab_fmag",
            f"compute rvelab_unb_pairs all {pair_compute}",
            f"compute rvelab_unb_contact all reduce aveabs c_rvelab_unb_pairs{column} inputs local"] + (
            [] if ellipses else ["compute rvelab_unb_cn all contact/atom"]) + [
            f"compute rvelab_unb_z rvelab_bulk reduce ave {per_atom}"]


def _ranges(tags):
    """Tags as LAMMPS id ranges (``3:7 9 12:13``)."""
    out, i = [], 0
    while i < len(tags):
        j = i
        while j + 1 < len(tags) and tags[j + 1] == tags[j] + 1:
            j += 1
        out.append(f"{tags[i]}:{tags[j]}" if j > i else f"{tags[i]}")
        i = j + 1
    return out
