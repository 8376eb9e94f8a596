"""The micro scale of an FE² run: one periodic granular RVE per macro sampling point.

The K RVEs are islands (:func:`rvelab.builders.islands.islands`) in a few
LAMMPS instances of ``per_instance`` RVEs each; one ``fix rve/periodic``
drives all RVEs of an instance, each with its own F (``rvelab.library``: one
call sets K deformation gradients, one reads K stresses). Instances are
split over the MPI ranks in contiguous blocks; each rank advances its own and
the first Piola-Kirchhoff stresses of all K are gathered on every rank. An
RVE's history (contacts, tangential springs, friction) lives in its instance
and persists across macro iterations and load steps.

Because an instance computes the same thing whichever rank owns it, the
results do not depend on the number of ranks as long as ``per_instance`` is
fixed (a run on 1 and on 2 ranks agree to the last bit). Relaxation is
``fix rve/relax`` (central differences with implicit mass-proportional
damping); each RVE's kinetic energy (translation and rotation) is summed per
island, so convergence is judged per RVE: E_kin / E_kin,max <= tol, the
maximum taken over the current relaxation.
"""

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rvelab.errors import RVEError, SetupError
from rvelab.fe2 import tangent
from rvelab.frame import Frame
from rvelab.lammps_rve import LammpsRVE
from rvelab.library import penalty_modes
from rvelab.outputs import RVEOutputs

FIX, RELAX, CONTACTS = "rvelab_P", "rvelab_relax", "rvelab_contacts"


@dataclass
class MicroSettings:
    """How an RVE is integrated and relaxed (the ``[micro]`` section of an FE² scene)."""

    timestep: float
    alpha: float  # fix rve/relax damping (1/time)
    tol: float  # E_kin / E_kin,max per RVE
    chunk: int  # steps between kinetic-energy checks
    max_steps: int  # per relaxation
    contact: list  # pair_style / pair_coeff lines
    penalty: tuple = ()
    skin: float = 0.1  # neighbour skin (length)
    weak_contact: list = ()  # pair lines of the RVEs of class 1 (a weakened band, [micro] weak_friction_angle)
    law: object = None  # rvelab.fe2.tangent.ContactLaw of the contacts (None: the law has no contact tangent)
    weak_law: object = None  # that of the RVEs of class 1


@dataclass
class FarmReport:
    """What a load step's record reads off the farm (:meth:`RVEFarm.step_report`), on all ranks."""

    outputs: RVEOutputs  # every RVE's outputs (leading axis K)
    outside: np.ndarray  # (K,) particles outside each RVE's frame box
    positions: np.ndarray = None  # (len(snapshots), N, 2) of the stored RVEs, None if none


def instance_groups(count, per_instance, sizes=None, classes=None):
    """The RVE indices of every instance: as few instances as ``per_instance`` allows, their
    sizes as equal as possible (so the ranks' shares are), or the given ``sizes`` (a
    checkpoint's). RVEs of another ``classes`` value (their own contact law) get instances of
    their own; the indices run in class order (stable), so without classes the groups are
    contiguous ranges."""
    if per_instance <= 0:
        raise SetupError(f"fe2 farm: rves_per_instance must be >= 1, got {per_instance}")
    classes = np.zeros(count, dtype=int) if classes is None else np.asarray(classes, dtype=int)
    order = np.argsort(classes, kind="stable")
    if sizes is None:
        out = []
        for c in np.unique(classes):
            members = order[classes[order] == c]
            out += list(np.array_split(members, -(-len(members) // per_instance)))
        return out
    if sum(sizes) != count:
        raise SetupError(f"fe2 farm: instance sizes {list(sizes)} do not add up to the {count} RVEs")
    edges = np.cumsum([0] + list(sizes))
    groups = [order[a:b] for a, b in zip(edges[:-1], edges[1:])]
    if any(len(np.unique(classes[g])) > 1 for g in groups):
        raise SetupError(f"fe2 farm: instance sizes {list(sizes)} mix RVEs of different contact laws; "
                         f"the checkpoint was written for another weak band")
    return groups


def legacy_groups(count, per_instance):
    """The instance sizes of checkpoints written before the sizes were balanced (and stored):
    full instances of ``per_instance`` RVEs, the rest in the last."""
    return [min(per_instance, count - s) for s in range(0, count, per_instance)]


def owned(groups, rank, size):
    """Indices of the instances owned by ``rank``: contiguous blocks."""
    return list(np.array_split(np.arange(len(groups)), size)[rank])


class RVEFarm:
    """K copies of ``rve`` (a jammed reference RVE) under one periodic fix per instance.

    Parameters
    ----------
    rve : rvelab.builders.rve.RVE
        The reference RVE (F = 1), one RVE in its frame, 2D discs.
    count : int
        Number of RVEs K (one per macro sampling point).
    micro : MicroSettings
    work : Path
        Directory for the instances' data and frame files.
    comm : communicator (:func:`rvelab.fe2.comm.world`)
    per_instance : int
        RVEs per LAMMPS instance.
    restart : list of bytes or None
        Restart files of this farm's instances (all K), to continue a checkpoint.
    prefix : str
        Name of the instances' subdirectories of ``work``.
    group_sizes : list of int or None
        RVEs per instance (a checkpoint's); default: balanced (:func:`instance_groups`).
    classes : (count,) int array or None
        1 for the RVEs with ``micro.weak_contact`` (a weakened band), 0 for the others.
    """

    def __init__(self, rve, count, micro, work, comm, per_instance, restart=None, prefix="instance",
                 group_sizes=None, classes=None):
        self.count, self.micro, self.comm = int(count), micro, comm
        self.natoms = rve.natoms
        self.classes = np.zeros(self.count, dtype=int) if classes is None else np.asarray(classes, dtype=int)
        if self.classes.any() and not len(micro.weak_contact):
            raise SetupError("fe2 farm: RVEs of class 1 (a weak band) need micro.weak_contact")
        self.groups = instance_groups(self.count, int(per_instance), group_sizes, self.classes)
        self.mine = owned(self.groups, comm.rank, comm.size)
        self.work, self.prefix = Path(work), prefix
        layouts = self._layout(rve, restart is not None)
        self.F = np.broadcast_to(np.eye(3), (self.count, 3, 3)).copy()
        self.instances = {}
        for g in self.mine:
            where = self.work / f"{prefix}-{g}"
            if restart is None or not (where / "rve.frame").exists():
                layouts[g].write(where)
            if restart is None:
                rve_g = self._start(g, where / "rve.data", where / "rve.frame")
            else:
                rve_g = self._resume(g, restart[g], where / "rve.frame")
            self.instances[g] = rve_g
        self.kinetic_max = np.zeros(self.count)
        self.last_P = None
        self.started = set()  # instances that have run: later runs continue them (run N pre no)
        # the smallest det F the fixes accept, the same on every rank (a rank may own no instance)
        self.min_det = max(v for part in comm.allgather([r.min_det for r in self.instances.values()])
                           for v in part)

    def _layout(self, rve, resuming):
        """The islands of every instance and the geometry the checks on F need.

        Islands grow with F: one and a half RVEs plus two contact ranges lie
        between them. A checkpoint continues in the layout its frame files
        were written with.
        """
        from rvelab.builders.islands import islands

        r = np.asarray(rve.radii)
        x = np.asarray(rve.positions)[:, :2]
        self.gap = 1.5 * np.ptp(x, axis=0).max() + 4 * r.max()
        layouts = [islands(rve, len(grp), self.gap) for grp in self.groups]
        self.origins = []
        for g, lay in enumerate(layouts):
            written = self.work / f"{self.prefix}-{g}" / "rve.frame"
            frame = Frame.read(written) if resuming and written.exists() else lay.frame
            self.origins.append(np.array([info.origin for info in frame.rves])[:, :2])
        # corners of an island's box (with the radii) about its RVE origin, which F maps
        lo = (x - r[:, None]).min(axis=0) - self.origins[0][0]
        hi = (x + r[:, None]).max(axis=0) - self.origins[0][0]
        self.corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [lo[0], hi[1]], [hi[0], hi[1]]])
        # neighbours (pitch: box + gap) touch when an equally deformed pair reaches half the pitch
        self.room = float(np.min((hi - lo + self.gap) / (hi - lo)))
        # the reference positions, to map the current ones back (outside())
        self.reference, self.rmax = x, float(r.max())
        # what the contact tangent needs of the RVE: its links (0-based), their vectors, its area
        self.links = np.asarray(rve.frame.links, dtype=int).reshape(-1, 2) - 1
        self.link_vectors = x[self.links[:, 1]] - x[self.links[:, 0]]
        self.volume = float(rve.volume)
        return layouts

    # -- instances ----------------------------------------------------------------
    def _rve(self, g, data=None, restart=None, frame=None):
        """The :class:`LammpsRVE` of instance ``g``: its islands under one periodic fix, relaxed by rve/relax."""
        from rvelab.fe2.comm import self_communicator

        m = self.micro
        where = f"fe2 farm, instance {g}" + (" (from checkpoint)" if restart is not None else "")
        contact = m.weak_contact if self.classes[self.groups[g][0]] else m.contact
        rve = LammpsRVE("P", frame, data=data, restart=restart, granular=True, interactions=contact,
                        timestep=m.timestep, neighbor=m.skin, penalty=m.penalty, fix_id=FIX, penalty_energy=False,
                        comm=self_communicator(self.comm), where=where)
        rve.command([f"fix {RELAX} all rve/relax alpha {float(m.alpha)!r}", "compute rvelab_ke all ke/atom"])
        if rve.particles != "ellipse":  # ellipses: their own inertia, kinetic_energies()
            rve.command("compute rvelab_erot all erotate/sphere/atom")
        else:  # the contact rows of the contact tangent (contact_tangents); computed only when read
            rve.command(f"compute {CONTACTS} all rve/ellipse/contacts")
        return rve

    def _start(self, g, data, frame):
        return self._rve(g, data=data, frame=frame)

    def _resume(self, g, blob, frame):
        with tempfile.TemporaryDirectory(dir=self.work) as tmp:
            path = Path(tmp) / "instance.restart"
            path.write_bytes(blob)
            return self._rve(g, restart=path, frame=frame)

    def close(self):
        for rve in self.instances.values():
            rve.close()
        self.instances = {}

    # -- F in, P out ----------------------------------------------------------------
    def set_F(self, F):
        """Deformation gradients (K, 3, 3) of all RVEs; take effect with the next steps."""
        F = np.asarray(F, dtype=float)
        if F.shape != (self.count, 3, 3):
            raise SetupError(f"fe2 farm: F must have shape ({self.count}, 3, 3), got {F.shape}")
        self._check_room(F)
        for g, rve in self.instances.items():
            rve.set_F(F[self.groups[g]])
        self.F = F.copy()

    def _check_room(self, F):
        """Refuse an F under which two islands of one instance could touch.

        Island k under F_k lies in the box spanned by O_k + F_k c over the
        corners c of its reference box (about its RVE origin O_k); two islands
        whose boxes overlap could exchange contacts.
        """
        for g, grp in enumerate(self.groups):
            mapped = np.einsum("kij,cj->kci", F[grp, :2, :2], self.corners) + self.origins[g][:, None, :]
            lo, hi = mapped.min(axis=1), mapped.max(axis=1)
            apart = ((hi[:, None, :] <= lo[None, :, :]) | (hi[None, :, :] <= lo[:, None, :])).any(axis=2)
            np.fill_diagonal(apart, True)
            if not apart.all():
                a, b = (int(grp[i]) for i in np.argwhere(~apart)[0])
                f = F[a, :2, :2].ravel()
                raise RVEError(
                    f"fe2 farm: the RVEs of sampling points {a} and {b} would touch in their LAMMPS "
                    f"instance: F of point {a} (F11 F12 F21 F22 = {f[0]:.4g} {f[1]:.4g} {f[2]:.4g} "
                    f"{f[3]:.4g}) stretches its island beyond the room left for it. Allowed: "
                    f"|F11| + |F12| and |F21| + |F22| up to about {self.room:.2g}; a deformation this "
                    f"large means the macro problem has localised at that point")

    def first_piola(self):
        """P (K, 3, 3) of every RVE, the same on all ranks."""
        mine = {g: rve.outputs().P for g, rve in self.instances.items()}
        out = np.empty((self.count, 3, 3))
        for part in self.comm.allgather(mine):
            for g, p in part.items():
                out[self.groups[g]] = p
        self.last_P = out
        return out

    def outputs(self):
        """:class:`RVEOutputs` of every RVE (leading axis K), on all ranks."""
        mine = {g: rve.outputs() for g, rve in self.instances.items()}
        names = ("sigma", "P", "volume", "residual", "rotation", "energy", "multiplier")
        out = {}
        for part in self.comm.allgather(mine):
            for g, o in part.items():
                for name in names:
                    value = getattr(o, name)
                    if name not in out:
                        out[name] = np.empty((self.count,) + value.shape[1:])
                    out[name][self.groups[g]] = value
        return RVEOutputs(**out)

    def contact_tangents(self):
        """dP̄/dF̄ (K, 4, 4) of every RVE at its current state from its contact network, the frame's
        penalty links included (:func:`rvelab.fe2.tangent.penalty_tangent`), on all ranks."""
        mine = {}
        for g in self.instances:
            law = self.micro.weak_law if self.classes[self.groups[g][0]] else self.micro.law
            if law is None:
                raise SetupError("fe2 farm: the contact tangent needs the thesis's law (pair rve/ellipse with "
                                 "measure depth, [contact] model = \"ellipse\", measure = \"depth\")")
            islands, (eps_f, eps_c) = self.contact_state(g)
            mine[g] = np.array([tangent.penalty_tangent(*tangent.stiffness(x, c, law), self.links, self.link_vectors,
                                                        self.volume, eps_f, eps_c) for c, x in islands])
        C = np.empty((self.count, 4, 4))
        for part in self.comm.allgather(mine):
            for g, c in part.items():
                C[self.groups[g]] = c
        return C

    def contact_state(self, g):
        """The contacts of this rank's instance ``g`` at its current state: ([(contacts, positions (N, 2)) of
        every island], (eps_f, eps_c) of its penalty links).

        The instance first evaluates its forces there (``run 0``, a setup, which changes no contact
        history) for its contact rows; its next run is a full setup again.
        """
        from lammps import LMP_SIZE_ROWS, LMP_STYLE_LOCAL, LMP_TYPE_ARRAY

        rve = self.instances[g]
        rve.run(0)
        self.started.discard(g)
        lmp = rve.lmp
        rows = np.zeros((0, 9))  # no contact at all (LAMMPS hands no array then): a stressless RVE
        if lmp.extract_compute(CONTACTS, LMP_STYLE_LOCAL, LMP_SIZE_ROWS):
            rows = np.asarray(lmp.numpy.extract_compute(CONTACTS, LMP_STYLE_LOCAL, LMP_TYPE_ARRAY),
                              dtype=float).reshape(-1, 9)
        _, eps_f, eps_c = penalty_modes(lmp, FIX)
        n = lmp.extract_setting("nlocal")
        tags = np.asarray(lmp.numpy.extract_atom("id"))[:n] - 1
        x = np.empty((len(self.groups[g]) * self.natoms, 2))
        x[tags] = np.asarray(lmp.numpy.extract_atom("x"))[:n, :2]
        a, b = rows[:, 7].astype(int) - 1, rows[:, 8].astype(int) - 1
        islands = []
        for island in range(len(self.groups[g])):
            sel = a // self.natoms == island
            c = tangent.Contacts(a=a[sel] % self.natoms, b=b[sel] % self.natoms, normal=rows[sel, :2],
                                 fn=rows[sel, 3], ft=rows[sel, 4], point=rows[sel, 5:7])
            islands.append((c, x[island * self.natoms:(island + 1) * self.natoms]))
        return islands, (eps_f, eps_c or 0.0)

    # -- stepping -------------------------------------------------------------------
    def kinetic_energies(self):
        """Kinetic energy (translation + rotation) of every RVE, (K,), on all ranks."""
        from lammps import LMP_STYLE_ATOM, LMP_TYPE_VECTOR

        mine = {}
        for g, rve in self.instances.items():
            lmp = rve.lmp
            n = lmp.extract_setting("nlocal")
            tags = np.asarray(lmp.numpy.extract_atom("id"))[:n]
            ke = np.array(lmp.numpy.extract_compute("rvelab_ke", LMP_STYLE_ATOM, LMP_TYPE_VECTOR)[:n])
            if rve.particles == "ellipse":  # (1/2) I w_z^2 with the ellipse's I = m (a^2 + b^2) / 4
                m = np.asarray(lmp.numpy.extract_atom("rmass"))[:n]
                ab = np.asarray(lmp.numpy.extract_atom("d2_ellipse"))[:n]
                wz = np.asarray(lmp.numpy.extract_atom("omega"))[:n, 2]
                ke += 0.125 * m * (ab ** 2).sum(axis=1) * wz ** 2
            else:
                ke += np.asarray(lmp.numpy.extract_compute("rvelab_erot", LMP_STYLE_ATOM, LMP_TYPE_VECTOR))[:n]
            island = (tags - 1) // self.natoms
            mine[g] = np.bincount(island, weights=ke, minlength=len(self.groups[g]))
        out = np.empty(self.count)
        for part in self.comm.allgather(mine):
            for g, e in part.items():
                out[self.groups[g]] = e
        return out

    def _run(self, g, steps):
        """``steps`` steps of instance ``g``. Between its runs only F changes (the fix applies a
        new F at the first step of a run that skips setup), so every run after the first
        continues the last one without LAMMPS's setup (neighbour lists, a force evaluation)."""
        self.instances[g].run(steps, pre=g not in self.started)
        self.started.add(g)

    def advance(self, steps):
        """Run every instance ``steps`` steps; returns the micro steps done (RVE-steps, all ranks)."""
        for g in self.instances:
            self._run(g, steps)
        return int(steps) * self.count

    def ramp_to(self, F, steps, batch):
        """Move every RVE's F linearly from its current value to ``F`` over ``steps`` steps, in
        runs of ``batch`` steps (F changes between runs); returns the micro steps done (RVE-steps)."""
        F_old, n = self.F.copy(), max(int(steps) // int(batch), 1)
        done = 0
        for j in range(1, n + 1):
            self.set_F(F_old + (j / n) * (np.asarray(F) - F_old))
            run = int(steps) * j // n - int(steps) * (j - 1) // n
            done += self.advance(run)
        return done

    def ramp_each(self, F, steps, batch):
        """Move every RVE's F linearly to ``F`` over its own ``steps`` (K,) steps, in runs of ``batch``.

        The islands of one instance step together, so an instance takes the most steps any of its
        RVEs needs; an instance whose RVEs need none does not run. Returns the micro steps done
        (RVE-steps over all ranks: an instance's steps times its RVEs).
        """
        F = np.asarray(F, dtype=float)
        self._check_room(F)  # and the start is admissible: the room is convex in F
        steps = np.asarray(steps, dtype=int)
        per_instance = [int(steps[grp].max()) if len(grp) else 0 for grp in self.groups]
        for g, rve in self.instances.items():
            grp, n_steps = self.groups[g], per_instance[g]
            if n_steps <= 0:  # not run: a changed F takes effect at its next run
                if not np.array_equal(F[grp], self.F[grp]):
                    rve.set_F(F[grp])
                continue
            start, n = self.F[grp].copy(), max(n_steps // int(batch), 1)
            for j in range(1, n + 1):
                rve.set_F(start + (j / n) * (F[grp] - start))
                self._run(g, n_steps * j // n - n_steps * (j - 1) // n)
        self.F = F.copy()
        return int(sum(n * len(grp) for n, grp in zip(per_instance, self.groups)))

    def relax(self, tol=None, max_steps=None, only=None, threshold=0.0):
        """Relax every RVE (or those of the mask ``only``) until E_kin / E_kin,max <= ``tol`` (per RVE,
        default [micro] tol) or E_kin <= ``threshold`` (an energy), or ``max_steps`` (default [micro]
        max_steps).

        Returns (micro steps done, all RVEs converged). An instance stops as soon
        as all its RVEs have converged; an RVE at rest from the start (nothing to
        relax, E_kin,max at round-off level) counts as converged, and so does one
        outside ``only``.
        """
        m = self.micro
        tol = m.tol if tol is None else float(tol)
        max_steps = m.max_steps if max_steps is None else int(max_steps)
        kmax = np.zeros(self.count)
        done = np.zeros(self.count, dtype=bool) if only is None else ~np.asarray(only, dtype=bool)
        #: steps each RVE took to converge in the last relaxation (max_steps if it did not)
        self.relax_steps = np.where(done, 0, max_steps)
        steps_total, n = 0, 0
        while n < max_steps and not done.all():
            for g in self.instances:
                if not done[self.groups[g]].all():
                    self._run(g, m.chunk)
            n += m.chunk
            ke = self.kinetic_energies()
            active = np.zeros(self.count, dtype=bool)
            for grp in self.groups:
                active[grp] = not done[grp].all()
            steps_total += m.chunk * int(active.sum())
            kmax = np.maximum(kmax, ke)
            resting = 1e-24 * self.natoms
            # an instance runs on until all its RVEs have converged
            now = active & ~done & ((ke <= tol * kmax) | (kmax <= resting) | (ke <= threshold))
            self.relax_steps[now] = n
            done |= now
            if done.all():
                return steps_total, True
        return steps_total, bool(done.all())

    def step_report(self, snapshots):
        """The :class:`FarmReport` of the current state, with the positions of the RVEs ``snapshots``."""
        positions = self.positions(snapshots) if len(snapshots) else None
        return FarmReport(outputs=self.outputs(), outside=self.outside(), positions=positions)

    # -- checkpoints ----------------------------------------------------------------
    def checkpoint_blobs(self):
        """(this rank's restart files {instance: bytes}, all instances' on rank 0 or None elsewhere)."""
        mine = self.own_restart_blobs()
        return mine, self.restart_blobs(mine)

    def own_restart_blobs(self):
        """Restart files of this rank's instances as bytes: {instance: bytes}.

        The next run of every instance then starts with a full setup, as a run
        resumed from these files does, so the two continue identically.
        """
        self.started.clear()
        return {g: rve.restart_bytes(self.work) for g, rve in self.instances.items()}

    def restart_blobs(self, mine=None):
        """Restart files of all instances as bytes, on rank 0 (None elsewhere); ``mine``: this
        rank's, if :meth:`own_restart_blobs` already wrote them."""
        mine = self.own_restart_blobs() if mine is None else mine
        parts = self.comm.gather(mine, root=0)
        if self.comm.rank != 0:
            return None
        out = [None] * len(self.groups)
        for part in parts:
            for g, blob in part.items():
                out[g] = blob
        return out

    def outside(self, margin=3.0):
        """Particles of every RVE (K,) that lie outside its frame box, on all ranks.

        The current positions are mapped back by F^-1 about their centroid; a
        particle further than ``margin`` largest radii outside the box of the
        reference positions has left the RVE's frame: the RVE is coming apart
        and its stress is no longer a material response.
        """
        x = self.positions(range(self.count))
        X, lo, hi = self.reference, self.reference.min(axis=0), self.reference.max(axis=0)
        back = np.einsum("kij,knj->kni", np.linalg.inv(self.F[:, :2, :2]), x - x.mean(axis=1, keepdims=True))
        back += X.mean(axis=0)
        pad = margin * self.rmax
        return np.sum(np.any((back < lo - pad) | (back > hi + pad), axis=2), axis=1)

    def positions(self, rves):
        """Current positions (len(rves), N, 2) of the listed RVEs (in their islands), on all ranks."""
        want = set(int(k) for k in rves)
        mine = {}
        for g, rve in self.instances.items():
            lmp = rve.lmp
            grp = self.groups[g]
            local = [k for k in grp if int(k) in want]
            if not local:
                continue
            n = lmp.extract_setting("nlocal")
            tags = np.asarray(lmp.numpy.extract_atom("id"))[:n]
            x = np.asarray(lmp.numpy.extract_atom("x"))[:n, :2]
            for k in local:
                island = int(np.flatnonzero(grp == k)[0])  # its place in the instance
                sel = (tags - 1) // self.natoms == island
                order = np.argsort(tags[sel])
                mine[int(k)] = x[sel][order]
        got = {}
        for part in self.comm.allgather(mine):
            got.update(part)
        return np.stack([got[int(k)] for k in rves])
