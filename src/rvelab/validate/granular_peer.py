"""Native LAMMPS as a peer for granular RVEs: a periodic box under ``fix deform`` vs the P-frame RVE.

One periodic packing (:func:`rvelab.build.periodic_packing`, spheres, Hertz-
Mindlin with friction) is used twice:

* **periodic box** (the peer): the packing in its own periodic, triclinic
  LAMMPS box; each load increment is driven by ``fix deform ... remap x`` over
  :data:`RAMP` steps (the box's edge vectors follow F), then relaxed; the
  stress is LAMMPS's ``compute pressure NULL virial`` with sigma = -p;
* **P-frame RVE** (rvelab): the same packing cut into an RVE
  (:func:`rvelab.build.granular_rve`: the particles the cell boundary crosses
  form the frame, on the - faces and copied to the + faces), driven by the
  scene driver's own instance and load step (``rvelab.driver``: ``fix
  rve/periodic``, ``fix_modify C F`` with an affine remap, then relaxed).

Both relax with the same :class:`rvelab.relax.QuasiStatic` section (the
thesis's damping schedule) to the same tolerance, along the same path
(uniaxial compression in steps, then simple shear F12, small strains).

What should agree, and what not. The P-RVE is the periodic medium with every
frame particle split into copies tied by penalty links, and its pair
interactions do not cross the faces (the copies carry them). A contact between
two particles of one face is therefore present at both faces (and an edge's at
four edges): the RVE's homogenized stress (the support-force stress of the
fix, which at equilibrium equals the virial of all contacts of the island)
counts those contacts twice (four times) where the periodic box counts them
once. That is the shared-boundary bias of the crystal (table 2b), here large
because a small packing's frame is a large part of it: the raw fix stress is
~20-30 % above the box at 150 spheres. Weighting every RVE contact by 1 / (the
number of RVE copies of the same periodic contact) - post-processing of
``compute pair/local`` forces (normal and tangential) and ``compute
property/local`` atom IDs, mapped to the packing's particles and lattice images
- removes it; what remains are the link residuals, the relaxation tolerance
and the different dynamics of the two relaxations (affine jump vs ``fix
deform`` ramp, doubled frame masses), which in a frictional packing leave
slightly different sliding histories: measured 0.2-1.4 % of the path's stress
scale in pressure and sigma_12, up to 5 % in single normal components
(150-1000 spheres, ``doc/validation.md`` table 5).
"""

import tempfile
import time
import tomllib
import warnings
from pathlib import Path

import numpy as np

from rvelab.engine import OwnsLammps, commands, lammps_instance
from rvelab.errors import ContactLossWarning
from rvelab.loadpath import path_from_rest
from rvelab.outputs import stress_from_pressure
from rvelab.relax import FIX as RELAX_FIX
from rvelab.relax import QuasiStatic
from rvelab.validate.report import Row, Table

#: MD steps of each ``fix deform`` increment of the periodic box
RAMP = 100

#: tolerance of the weighted P-RVE against the periodic box (pressure and sigma_12, relative to the
#: largest stress component along the path), and of the identity fix stress = contact virial
TOL = 0.05
TOL_VIRIAL = 1e-2

CASES = {
    # (spheres, seed): quick runs the first, the full benchmark all
    True: [(150, 1)],
    False: [(150, 1), (150, 2), (150, 3), (400, 1), (1000, 1)],
}

SCENE = """
[scene]
name = "granular-peer-{n}-{seed}"
kind = "granular"
description = "{n} spheres at packing fraction {phi}: P-frame RVE against the periodic box"
units = "lj"
timestep = 2e-3
seed = {seed}

[build]
data = "{work}/rve.data"
frame = "{work}/rve.frame"

[contact]
model = "hertz"
youngs_modulus = 1e4
poisson = 0.3
friction_angle = 25.0
normal_damping = 0.5
tangential_damping = 1.0

[constraints]
run = ["P"]
enforce = "{enforce}"
counted_once = "{counted_once}"

[load]
path = "compression_shear"
compression = 0.04
compression_steps = 4
shear = 0.02
shear_steps = 2
shear_component = [1, 2]

[relax]
method = "thesis"
tol = 1e-6
max_steps = 40000
chunk = 50
alpha_g0 = 2.0
n_r0 = 100
alpha_bar = 2000.0
"""

RADII = (0.8, 1.2)
PACKING_FRACTION = 0.60


def _f(v):
    return repr(float(v))


def write_box_data(packing, path, density=1.0):
    """LAMMPS data file of the packing in its periodic (triclinic) cell, ``atom_style sphere``."""
    cell, lo = packing.cell, packing.lo
    lines = [f"rvelab periodic packing, {len(packing.radii)} spheres", "", f"{len(packing.radii)} atoms",
             "1 atom types", ""]
    for d, name in enumerate("xyz"):
        lines.append(f"{_f(lo[d])} {_f(lo[d] + cell[d, d])} {name}lo {name}hi")
    lines.append(f"{_f(cell[1, 0])} {_f(cell[2, 0])} {_f(cell[2, 1])} xy xz yz")
    lines += ["", "Atoms # sphere", ""]
    lines += [f"{i + 1} 1 {_f(2 * r)} {_f(density)} {_f(p[0])} {_f(p[1])} {_f(p[2])}"
              for i, (r, p) in enumerate(zip(packing.radii, packing.positions))]
    Path(path).write_text("\n".join(lines) + "\n")


class PeriodicPackingBox(OwnsLammps):
    """The packing in a periodic LAMMPS box, driven by ``fix deform`` and relaxed quasi-statically."""

    def __init__(self, packing, scene, workdir):
        if packing.dimension != 3:
            raise ValueError("PeriodicPackingBox: spheres (dimension 3) only")
        self.packing, self.scene = packing, scene
        data = Path(workdir) / "box.data"
        write_box_data(packing, data, scene["build"]["density"])
        from rvelab.models import contact_commands

        dt = scene["scene"]["timestep"]
        self.lmp = lammps_instance()
        where = "periodic packing box"
        commands(self.lmp, ["units lj", "dimension 3", "atom_style sphere", "atom_modify map array",
                            "boundary p p p", f"read_data {data}"], where=where)
        commands(self.lmp, contact_commands(scene["contact"], scene.path, float(packing.radii.mean())),
                 where=where)
        commands(self.lmp, [f"timestep {dt!r}", "neighbor 0.1 bin", "neigh_modify every 1 delay 0 check yes",
                            "compute rvelab_p all pressure NULL virial"], where=where)
        self.relaxation = QuasiStatic(scene["relax"], dt, where=where, frame_tags=())
        self.relaxation.setup(self.lmp)

    def load_step(self, F):
        """Deform the box to F (edge vectors F a_i) with ``fix deform`` over :data:`RAMP` steps, relax."""
        F = np.asarray(F, dtype=float)
        cell, lo = self.packing.cell, self.packing.lo
        new = cell @ F.T  # rows: the deformed edge vectors
        if not np.allclose(new[np.triu_indices(3, 1)], 0.0):
            raise ValueError(f"PeriodicPackingBox: F must keep the cell lower triangular, got {F.tolist()}")
        where = f"periodic packing box at F = {F.ravel().round(6).tolist()}"
        box = " ".join(f"{name} final {_f(lo[i])} {_f(lo[i] + new[i, i])}" for i, name in enumerate("xyz"))
        tilt = f"xy final {_f(new[1, 0])} xz final {_f(new[2, 0])} yz final {_f(new[2, 1])}"
        lines = [f"fix rvelab_deform all deform 1 {box} {tilt} remap x", f"run {RAMP} post no",
                 "unfix rvelab_deform"]
        if self.scene["relax"]["method"] == "thesis":  # the ramp runs at the schedule's starting damping
            lines.insert(0, f"fix_modify {RELAX_FIX} alpha {float(self.scene['relax']['alpha_g0'])!r}")
        commands(self.lmp, lines, where=where)
        return self.relax()

    def relax(self):
        r = self.relaxation.relax(self.lmp)
        commands(self.lmp, "run 0 post no", where="periodic packing box")
        return r

    def stress(self):
        """(3, 3) Cauchy stress sigma = -p (force/area), from ``compute pressure NULL virial``."""
        return stress_from_pressure(self.lmp, [self.lmp.extract_compute("rvelab_p", 0, 1)[i] for i in range(6)])


def source_images(positions, packing):
    """Packing particle and lattice image (integer cell translation) of each RVE particle."""
    from scipy.spatial import cKDTree

    inv = np.linalg.inv(packing.cell)
    s_p = (packing.positions - packing.lo) @ inv
    s_a = (np.asarray(positions) - packing.lo) @ inv

    def wrap(s):
        w = s - np.floor(s)
        return np.where(w >= 1.0, w - 1.0, w)

    dist, src = cKDTree(wrap(s_p), boxsize=1.0).query(wrap(s_a))
    if dist.max() > 1e-8:
        raise ValueError(f"source_images: an RVE particle is no image of a packing particle "
                         f"(fractional distance {dist.max():.2e})")
    return src, np.rint(s_a - s_p[src]).astype(int)


class ContactVirial:
    """Contact virial of an RVE instance, raw and weighted by 1 / multiplicity of each periodic contact.

    Adds ``compute pair/local dx dy dz fx fy fz p1 p2 p3 cutoff radius`` (branch
    vector, normal force, and for ``pair granular`` the tangential force) and
    ``compute property/local patom1 patom2 cutoff radius`` (the atom IDs of the
    same pairs, in the same order) to the instance.
    """

    def __init__(self, lmp, src, image):
        self.lmp, self.src, self.image = lmp, np.asarray(src), np.asarray(image)
        commands(lmp, ["compute rvelab_peer_f all pair/local dx dy dz fx fy fz p1 p2 p3 cutoff radius",
                       "compute rvelab_peer_id all property/local patom1 patom2 cutoff radius"],
                 where="contact virial")

    def contacts(self):
        """Branch vectors r = x_1 - x_2, forces on atom 1, 0-based atom indices (C, 2)."""
        from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY

        a = np.array(self.lmp.numpy.extract_compute("rvelab_peer_f", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY))
        ids = np.array(self.lmp.numpy.extract_compute("rvelab_peer_id", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY))
        a, ids = a.reshape(-1, 9), ids.reshape(-1, 2).astype(np.int64) - 1
        return a[:, :3], a[:, 3:6] + a[:, 6:9], ids

    def multiplicity(self, ids):
        """How many RVE contacts are copies of the same periodic contact (1 inside, 2 on a face, 4 on an edge)."""
        a, b = ids[:, 0], ids[:, 1]
        sa, sb, d = self.src[a], self.src[b], self.image[a] - self.image[b]
        swap = sa > sb
        key = np.c_[np.where(swap, sb, sa), np.where(swap, sa, sb), np.where(swap[:, None], -d, d)]
        if not len(key):
            return np.zeros(0, dtype=int)
        _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
        return counts[inverse.reshape(-1)]

    def stresses(self, volume):
        """(raw, weighted) Cauchy stress -sum f (x) r / |v| of the RVE's contacts, and the multiplicities."""
        r, f, ids = self.contacts()
        m = self.multiplicity(ids)
        raw = -np.einsum("ci,cj->ij", r, f) / volume
        weighted = -np.einsum("ci,cj,c->ij", r, f, 1.0 / np.maximum(m, 1)) / volume
        return raw, weighted, m


def load_scene_text(n, seed, work, enforce="penalty", counted_once="off"):
    from rvelab.scene import validate

    text = SCENE.format(n=n, seed=seed, phi=PACKING_FRACTION, work=work, enforce=enforce,
                        counted_once=counted_once)
    return validate(tomllib.loads(text), Path(work) / "peer.toml", text)


def build_case(n, seed, work):
    """The packing and its P-RVE (written into ``work``), and the build time."""
    from rvelab.build import granular_rve, periodic_packing

    work = Path(work)
    work.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    packing = periodic_packing(n, RADII, PACKING_FRACTION, dimension=3, seed=seed)
    rve = granular_rve(packing)
    rve.write(work)
    return packing, rve, time.perf_counter() - t0


def run_case(n, seed, workdir=None, log=None, enforce="penalty", counted_once="off"):
    """Both sides along the scene's path; returns a dict of per-step arrays and timings.

    ``workdir`` keeps the RVE, the box's data file and the scene (default: a
    temporary directory, removed afterwards). ``enforce`` and ``counted_once``
    go to the P-RVE's ``[constraints]``.
    """
    if workdir is None:
        with tempfile.TemporaryDirectory(prefix=f"rvelab-peer-{n}-") as tmp:
            return run_case(n, seed, tmp, log, enforce, counted_once)
    work = Path(workdir)
    packing, rve, t_build = build_case(n, seed, work)
    scene = load_scene_text(n, seed, work, enforce, counted_once)
    out = {"n": n, "seed": seed, "rve_particles": rve.natoms, "frame": len(rve.frame.tags), "build_s": t_build}
    out.update(rve_side(scene, packing, rve, work))
    out.update(box_side(scene, packing, work))
    if log:
        log(f"  granular peer n={n} seed={seed}: build {t_build:.1f} s, P-RVE {out['rve_s']:.1f} s, "
            f"periodic box {out['box_s']:.1f} s")
    return out


def rve_side(scene, packing, rve, work):
    """The P-RVE along the scene's path: the driver's own instance and load step (fix rve/periodic)."""
    from rvelab.load_steps import load_step
    from rvelab.scene_rve import scene_rve

    path = path_from_rest(scene["load"], 3)
    out = {"path": path}
    t0 = time.perf_counter()
    sim = scene_rve(scene, "P", work / "rve.data", work / "rve.frame", work)
    losses = 0
    try:
        step = load_step(scene, sim, "P", work / "rve.frame")
        virial = ContactVirial(sim.lmp, *source_images(rve.positions, packing))
        sig, raw, weighted, mult, steps = [], [], [], [], []
        for k, f in enumerate(path):
            sim.set_F(f)
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", ContactLossWarning)
                record, _ = step(k)
            losses += sum(issubclass(w.category, ContactLossWarning) for w in caught)
            r, w, m = virial.stresses(record["volume"])
            sig.append(record["sigma"])
            raw.append(r)
            weighted.append(w)
            mult.append(np.bincount(m, minlength=5)[1:5])
            steps.append(record["relax_steps"])
    finally:
        sim.close()
    out.update(rve_sigma=np.array(sig), rve_virial=np.array(raw), rve_weighted=np.array(weighted),
               multiplicity=np.array(mult), rve_steps=np.array(steps), rve_s=time.perf_counter() - t0,
               contact_loss_warnings=losses)
    return out


def box_side(scene, packing, work):
    """The peer along the scene's path: the packing's periodic box under fix deform."""
    path = path_from_rest(scene["load"], 3)
    out = {}
    t0 = time.perf_counter()
    box_sigma, box_steps = [], []
    with PeriodicPackingBox(packing, scene, work) as box:
        for k, f in enumerate(path):
            r = box.relax() if k == 0 else box.load_step(f)
            box_sigma.append(box.stress())
            box_steps.append(r.steps)
    out.update(box_sigma=np.array(box_sigma), box_steps=np.array(box_steps), box_s=time.perf_counter() - t0)
    return out


def pressure(s):
    return -np.trace(s, axis1=-2, axis2=-1) / 3.0


def _label(f):
    return f"F11 {f[0, 0]:.3f}, F12 {f[0, 1]:.3f}"


def case_rows(table, c, per_step):
    """Rows of one case: per load step (``per_step``) or the worst step only."""
    box, w, raw, sig, path = c["box_sigma"], c["rve_weighted"], c["rve_virial"], c["rve_sigma"], c["path"]
    scale = float(np.abs(box).max())
    name = f"{c['n']} spheres, seed {c['seed']}"
    pb, pw, pr = pressure(box), pressure(w), pressure(sig)
    if per_step:
        for k in range(1, len(path)):
            where = f"{name}, step {k} ({_label(path[k])})"
            table.add(Row.compare(f"{where}: pressure, P-RVE weighted vs periodic box", pw[k], pb[k], TOL,
                                  scale=scale))
            table.add(Row.compare(f"{where}: sigma_12, P-RVE weighted vs periodic box", w[k, 0, 1], box[k, 0, 1],
                                  TOL, scale=scale))
            table.add(Row.info(f"{where}: pressure, P-RVE fix stress (unweighted)", pr[k], pb[k]))
    else:
        ep = np.abs(pw - pb)[1:] / scale
        es = np.abs(w[:, 0, 1] - box[:, 0, 1])[1:] / scale
        kp, ks = int(np.argmax(ep)) + 1, int(np.argmax(es)) + 1
        table.add(Row.compare(f"{name}: pressure, P-RVE weighted vs periodic box, worst step ({kp})",
                              pw[kp], pb[kp], TOL, scale=scale))
        table.add(Row.compare(f"{name}: sigma_12, P-RVE weighted vs periodic box, worst step ({ks})",
                              w[ks, 0, 1], box[ks, 0, 1], TOL, scale=scale))
    kc = int(np.argmax(path[:, 0, 0] == path[:, 0, 0].min()))  # end of the compression
    table.add(Row.info(f"{name}: P-RVE fix stress / periodic box, pressure at the end of compression - 1",
                       pr[kc] / pb[kc] - 1.0, note="bias of the frame-frame contacts counted on both faces"))
    table.add(Row.info(f"{name}: all components, P-RVE weighted vs periodic box (worst step)",
                       float(np.abs(w - box).max() / scale), note="largest component difference / path scale"))
    cons = float(np.abs(sig - raw).max() / scale)
    table.add(Row(f"{name}: fix stress vs contact virial of the RVE (static equilibrium)", cons, 0.0, cons,
                  TOL_VIRIAL, bool(np.isfinite(cons) and cons <= TOL_VIRIAL), "",
                  "largest component difference / path scale"))


def run(quick=True, log=None):
    """The table of the granular peer comparison and the raw case data."""
    t0 = time.perf_counter()
    table = Table("granular_peer", "5. Granular packing: P-frame RVE vs the same packing in a periodic LAMMPS "
                                   "box under fix deform")
    cases = []
    for i, (n, seed) in enumerate(CASES[quick]):
        c = run_case(n, seed, log=log)
        cases.append(c)
        case_rows(table, c, per_step=i == 0)
    c = cases[0]
    table.notes += [
        f"{PACKING_FRACTION} packing fraction, radii {RADII}, Hertz-Mindlin E = 1e4, nu = 0.3, friction 25 deg, "
        f"lj units; path: F11 1 -> 0.96 in 4 steps, then F12 0 -> 0.02 in 2; relaxation: thesis schedule "
        f"to E_kin/E_kin,max <= 1e-6; the box deforms by fix deform over {RAMP} steps per increment.",
        "weighted: every RVE contact / number of its copies (frame-frame contacts of a face appear on both "
        "faces, of an edge on four); errors are relative to the largest stress component along the path.",
        f"first case: {c['rve_particles']} RVE particles ({c['frame']} frame) for {c['n']} in the box; "
        f"contact copies per step (1, 2, 3, 4): {c['multiplicity'][-1].tolist()}; relaxation steps RVE "
        f"{c['rve_steps'][1:].astype(int).tolist()}, box {c['box_steps'][1:].tolist()}.",
    ]
    if any(c["contact_loss_warnings"] for c in cases):
        table.notes.append(f"contact-loss warnings of the P-RVE: {[c['contact_loss_warnings'] for c in cases]}")
    table.wall = time.perf_counter() - t0
    return table, cases
