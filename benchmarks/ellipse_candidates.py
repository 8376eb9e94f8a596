"""Two ways to model 2D elliptical grains with LAMMPS's own machinery, measured side by side.

Candidates (semi-axes a >= b, density RHO per unit area; mass and moment of inertia are always
those of the exact ellipse, rho pi a b and m (a^2 + b^2) / 4):

  body20     BODY package: ``atom_style body rounded/polygon``, a polygon of 20 vertices on the
             ellipse at t_i = 2 (i-1) pi / 20 (thesis 4.9-4.10), rounded by RR_FRAC * b;
             ``pair_style body/rounded/polygon c_n c_t mu DELTA_UA 0``, ``fix nve/body``.
  body20in   the same with the vertices moved inward by the rounding radius along the ellipse's
             normal, so the rounded outline lies inside the ellipse and touches it at the t_i
             (with the vertices on the ellipse the outline bulges out by the rounding radius).
  clumpN     RIGID package: N overlapping discs on the major axis, each the largest disc inside
             the ellipse at its centre (clump_discs), one ``fix rigid/small molecule`` body per
             ellipse with the exact mass and inertia from an infile; ``pair_style granular``
             hooke + linear_history, ``neigh_modify exclude molecule/intra all``; N = 5, 10, 20.

Measurements:

  incline  thesis 5.2.1: one ellipse (a = 20, b = 10) released at rest GAP above a 25 deg plane
           (gravity tilted by 25 deg, horizontal floor), long axis at -30 deg (leaning back: its
           lowest point is down-slope of the centre, so it settles without tipping over) and at
           +30 deg (it tips over down-slope first; tumbling, chaotic), friction angle 30 deg,
           k_n = k_t = 1e8, damping ZETA of critical, dt = 0.01. After the settling time: at rest or
           not, the long axis's angle to the plane (exact rest angle: rest_angle_exact), and the
           creep, the distance the centre moves along the plane in 10^4 steps, over b (accepted
           below 1e-3). A disc of equal area (r = sqrt(a b)) with the same model: its distance in
           the same total time. body20's plane is a fixed long rounded rectangle body (pair
           forces) or ``fix wall/body/polygon``; the clumps' is ``fix wall/gran`` with the same
           contact law. body_mu_check shows what mu does in body/rounded/polygon here.
  shape    random pairs of ellipses (a in [10, 31], a/b in [1.2, 3.1]) placed along a random
           direction so that the EXACT depth (rvelab.ellipse_geometry) is 1e-3 b_min;
           frictionless, undamped ``run 0``; the force on B is the model's normal, compared with
           the exact one (accepted within 1 deg for every pose). Also with B moved until the
           model's own overlap |F_B| / k_n is 1e-3 b_min: the normal error there, and the exact
           depth at that position (the shape error in depth).
  cost     a dense periodic assembly of 32 x 32 ellipses (aligned stretched-hexagonal lattice,
           every ellipse touching 6 neighbours, +-1 deg orientation noise, compressed by 0.2 %)
           against as many discs of equal area (``pair_style granular``, ``fix nve/sphere``);
           wall and CPU microseconds per particle-step over 2000 steps after 200, serial, one
           thread, dt = COST_DT (accepted up to 5x discs).

Every run is a child process of this script (run_child), so that a LAMMPS segfault
(``fix wall/body/polygon`` and ``pair body/rounded/polygon`` have them) is reported, not fatal.

    .venv/bin/python benchmarks/ellipse_candidates.py [--only incline|shape|cost] [--quick]

Prints plain-text tables; writes benchmarks/results/ellipse_candidates/results[_quick].json
(--quick: settle 100 instead of 300 time units, 40 instead of 200 poses, 500 timed steps).
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: no spinning BLAS threads

import argparse  # noqa: E402
import json  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from rvelab.engine import lammps_instance  # noqa: E402

try:
    from rvelab.ellipse_geometry import Ellipse, contact
except ImportError:  # the installed package predates the module: load it from the source tree
    import importlib.util

    _src = Path(__file__).resolve().parents[1] / "src" / "rvelab" / "ellipse_geometry.py"
    _spec = importlib.util.spec_from_file_location("ellipse_geometry", _src)
    _mod = importlib.util.module_from_spec(_spec)
    _spec.loader.exec_module(_mod)
    Ellipse, contact = _mod.Ellipse, _mod.contact

OUT = Path(__file__).resolve().parent / "results" / "ellipse_candidates"

# thesis 5.2.1 parameters
A, B = 20.0, 10.0
RHO, G = 100.0, 9.81
SLOPE = np.radians(25.0)
MU = np.tan(np.radians(30.0))
KN = KT = 1e8
DT = 0.01
THETA0 = np.radians(-30.0)  # long axis to the plane; down-slope is +x, so -30 deg leans back
GAP = 0.01 * B  # initial gap between the lowest point and the plane
ZETA = 0.1  # contact damping, fraction of critical for mass m against a fixed plane
CREEP_STEPS = 10_000
CREEP_LIMIT = 1e-3  # creep / b per 10^4 steps
NORMAL_LIMIT = 1.0  # degrees

NV = 20  # polygon vertices
RR_FRAC = 0.02  # rounding radius / b: about the largest gap of the inscribed 20-gon (0.025 b at a/b = 2)
DELTA_UA = 1e6  # so body/rounded/polygon's contact-length factor j_a stays 1 (no force scaling)
FLOOR_L, FLOOR_H = 20000.0, 20.0  # the fixed rectangle that is the plane for body20
CLUMP_NS = (5, 10, 20)


# ---------------------------------------------------------------- geometry


def ellipse_mass(a, b):
    return RHO * np.pi * a * b


def lamina_inertia(m, a, b, theta):
    """(ixx, iyy, izz, ixy) of a uniform elliptical lamina in the lab frame (LAMMPS wants these)."""
    c, s = np.cos(theta), np.sin(theta)
    r = np.array([[c, -s], [s, c]])
    i2 = r @ np.diag([m * b * b / 4, m * a * a / 4]) @ r.T
    return i2[0, 0], i2[1, 1], m * (a * a + b * b) / 4, i2[0, 1]


def rotate(xy, theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.asarray(xy) @ np.array([[c, s], [-s, c]])


def polygon_vertices(a, b, theta, nv=NV, inset=0.0):
    """Vertices at t_i = 2 pi i / nv (counter-clockwise, as LAMMPS needs), offsets from the centre.

    inset = 0: on the ellipse. inset = rr: moved inward by rr along the ellipse's normal, so that the
    rounded vertex (radius rr) touches the ellipse at the point t_i from inside."""
    t = 2 * np.pi * np.arange(nv) / nv
    n = np.stack([np.cos(t) / a, np.sin(t) / b], axis=1)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return rotate(np.stack([a * np.cos(t), b * np.sin(t)], axis=1) - inset * n, theta)


def clump_discs(a, b, n):
    """Local x of the n disc centres on the major axis and their radii.

    The centres are evenly spaced on [-x_e, x_e], x_e = a - b^2/a, and each radius is the largest
    disc inside the ellipse at that centre, r(x) = b sqrt(1 - x^2 / (a^2 - b^2)): the end discs are
    the osculating circles at the tips (radius b^2/a, touching the tips) and the middle ones touch
    the flanks, so the clump's outline is inscribed and touches the ellipse at 2n points.
    """
    xe = a - b * b / a
    x = np.linspace(-xe, xe, n)
    return x, b * np.sqrt(np.clip(1 - x * x / (a * a - b * b), 0.0, None))


def rest_angle_exact(a, b, slope):
    """Stable rest angle (deg) of the long axis on the incline: tan(slope) = (a^2-b^2) s c / (a^2 s^2 + b^2 c^2).

    The lower root: the centre is then straight above the contact along gravity (the other root is unstable).
    """
    t = np.tan(slope)
    k = a * a - b * b
    # t (a^2 u^2 + b^2) = k u, u = tan(angle)
    u = (k - np.sqrt(k * k - 4 * t * t * a * a * b * b)) / (2 * t * a * a)
    return np.degrees(np.arctan(u))


# ---------------------------------------------------------------- LAMMPS data files


def _values_lines(vals, per_line=3):
    # read_data has a line-length limit: a few values per line
    return [" ".join(f"{v:.15g}" for v in vals[k:k + per_line]) for k in range(0, len(vals), per_line)]


def body_entry(aid, vertices, m, inertia, rr):
    """Bodies-section lines of a rounded polygon (vertex offsets (N, 2), lab inertia (ixx, iyy, izz, ixy))."""
    ixx, iyy, izz, ixy = inertia
    vals = [ixx, iyy, izz, ixy, 0.0, 0.0] + [v for p in vertices for v in (p[0], p[1], 0.0)] + [2 * rr]
    return [f"{aid} 1 {len(vals)}", f"{len(vertices)}"] + _values_lines(vals)


def write_body_data(path, bodies, box, ntypes=1):
    """bodies: dicts with id, type, mass, centre, vertices, inertia, rr."""
    (xlo, xhi), (ylo, yhi) = box
    lines = ["rounded polygons (ellipse_candidates.py)", "", f"{len(bodies)} atoms", f"{len(bodies)} bodies",
             f"{ntypes} atom types", "", f"{xlo} {xhi} xlo xhi", f"{ylo} {yhi} ylo yhi", "-0.5 0.5 zlo zhi",
             "", "Atoms", ""]
    lines += [f"{p['id']} {p['type']} 1 {p['mass']:.15g} {p['centre'][0]:.15g} {p['centre'][1]:.15g} 0"
              for p in bodies]
    lines += ["", "Bodies", ""]
    for p in bodies:
        lines += body_entry(p["id"], p["vertices"], p["mass"], p["inertia"], p["rr"])
    Path(path).write_text("\n".join(lines) + "\n\n")


def ellipse_body(aid, e, inset=False, rr_frac=RR_FRAC, nv=NV):
    """A rounded 20-gon for ellipse e; inset: vertices moved inward by the rounding radius (body20in)."""
    m, rr = ellipse_mass(e.a, e.b), rr_frac * e.b
    return {"id": aid, "type": 1, "mass": m, "centre": e.centre, "rr": rr,
            "vertices": polygon_vertices(e.a, e.b, e.theta, nv, rr if inset else 0.0),
            "inertia": lamina_inertia(m, e.a, e.b, e.theta)}


def disc_body(aid, centre, r, m):
    return {"id": aid, "type": 1, "mass": m, "centre": centre, "rr": r, "vertices": np.zeros((1, 2)),
            "inertia": (m * r * r / 4, m * r * r / 4, m * r * r / 2, 0.0)}


def floor_body(aid, rr):
    """The plane for body20: a long fixed rectangle whose rounded top surface is y = 0."""
    hl, hh = FLOOR_L / 2, FLOOR_H / 2
    m = 1e12  # never integrated; only its shape matters
    verts = np.array([(-hl, -hh), (hl, -hh), (hl, hh), (-hl, hh)])
    inertia = (m * FLOOR_H**2 / 12, m * FLOOR_L**2 / 12, m * (FLOOR_L**2 + FLOOR_H**2) / 12, 0.0)
    return {"id": aid, "type": 2, "mass": m, "centre": (0.0, -hh - rr), "rr": rr, "vertices": verts,
            "inertia": inertia}


def write_disc_data(path, discs, box):
    """Discs for atom_style hybrid sphere bond (the bond part only carries the molecule ID).

    discs: rows (x, y, radius, mol); the masses are set afterwards with ``set``."""
    (xlo, xhi), (ylo, yhi) = box
    lines = ["discs (ellipse_candidates.py)", "", f"{len(discs)} atoms", "1 atom types", "",
             f"{xlo} {xhi} xlo xhi", f"{ylo} {yhi} ylo yhi", "-0.5 0.5 zlo zhi", "", "Atoms # hybrid", ""]
    lines += [f"{k + 1} 1 {x:.15g} {y:.15g} 0 {2 * r:.15g} 1 {int(mol)}" for k, (x, y, r, mol) in enumerate(discs)]
    Path(path).write_text("\n".join(lines) + "\n")


def clump_rows(ellipses, n):
    """Disc rows (x, y, r, mol) of one clump per ellipse, molecule k + 1 for ellipse k."""
    rows = []
    for k, e in enumerate(ellipses):
        x, r = clump_discs(e.a, e.b, n)
        xy = np.asarray(e.centre)[:2] + rotate(np.stack([x, np.zeros(n)], axis=1), e.theta)
        rows += [(p[0], p[1], ri, k + 1) for p, ri in zip(xy, r)]
    return rows


def write_rigid_infile(path, ellipses):
    """Exact ellipse mass, centre and inertia for fix rigid/small (overlapping discs would miscount them)."""
    lines = [f"{len(ellipses)}"]
    for k, e in enumerate(ellipses):
        m = ellipse_mass(e.a, e.b)
        ixx, iyy, izz, ixy = lamina_inertia(m, e.a, e.b, e.theta)
        lines.append(f"{k + 1} {m:.15g} {e.centre[0]:.15g} {e.centre[1]:.15g} 0 "
                     f"{ixx:.15g} {iyy:.15g} {izz:.15g} {ixy:.15g} 0 0 0 0 0 0 0 0 0 0 0")
    Path(path).write_text("\n".join(lines) + "\n")


# ---------------------------------------------------------------- LAMMPS set-ups

BODY_HEAD = """units lj
dimension 2
boundary {boundary}
atom_style body rounded/polygon 1 {nv}
atom_modify map array
read_data {data}
comm_modify vel yes {comm}
"""

DISC_HEAD = """units lj
dimension 2
boundary {boundary}
atom_style hybrid sphere bond
atom_modify map array
read_data {data}
comm_modify vel yes {comm}
"""


# a few particles in a huge box (room to roll and bounce): no bins for neighbours (the floor's enclosing
# radius also exceeds its height) nor for sorting the atoms (which would allocate bins over the box)
HUGE_BOX = ["neighbor 1.0 nsq", "atom_modify sort 0 0.0"]

# fix rigid removes the discs' rotational dof too, which plain compute temp does not count (dof < 0)
TEMP_SPHERE = ["compute tsph all temp/sphere", "thermo_modify temp tsph"]


def damping_body(m):
    """body/rounded/polygon's c_n (force per velocity): ZETA of critical for mass m."""
    return ZETA * 2 * np.sqrt(KN * m)


def damping_granular(m):
    """pair granular's eta_n0 with damping mass_velocity (per time): ZETA of critical for mass m."""
    return ZETA * 2 * np.sqrt(KN / m)


def granular_model(m, mu=MU, damped=True):
    """The hooke + linear_history contact (used by pair_coeff and fix wall/gran)."""
    eta = damping_granular(m) if damped else 0.0
    return (f"hooke {KN:g} {eta:.10g} tangential linear_history {KT:g} 1.0 {mu:.10g} "
            f"damping mass_velocity")


def body_pair(c_n, c_t, mu):
    return [f"pair_style body/rounded/polygon {c_n:.10g} {c_t:.10g} {mu:.10g} {DELTA_UA:g} 0.0",
            f"pair_coeff * * {KN:g} 0.0"]


def run_lines(lmp, lines):
    lmp.commands_string("\n".join(lines))


def forces_by(lmp, key):
    """Sum of the per-atom forces grouped by key (key[i] for the atom with tag i + 1; serial run)."""
    order = np.argsort(lmp.numpy.extract_atom("id"))
    f = lmp.numpy.extract_atom("f")[order, :2]
    return {k: f[key == k].sum(axis=0) for k in np.unique(key)}


def body_state(lmp):
    """(x, y, long-axis angle in deg) of body 1, the angle from its vertex 0 (the t = 0 tip)."""
    from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY

    tags = lmp.numpy.extract_atom("id")
    x = lmp.numpy.extract_atom("x")[int(np.flatnonzero(tags == 1)[0])]
    loc = lmp.numpy.extract_compute("cb", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)
    v = loc[loc[:, 0] == 1][0, 1:3] - x[:2]
    return x[0], x[1], _axis_angle(v)


def clump_state(lmp, n):
    """(x, y, long-axis angle in deg) of clump 1: mean of its discs and the first-to-last disc direction."""
    tags = lmp.numpy.extract_atom("id")
    x = lmp.numpy.extract_atom("x")[np.argsort(tags)][:n, :2]
    c = x.mean(axis=0)
    return c[0], c[1], _axis_angle(x[-1] - x[0])


def _axis_angle(v):
    """Angle (deg) of an axis direction (either end), in [-90, 90)."""
    return (np.degrees(np.arctan2(v[1], v[0])) + 90.0) % 180.0 - 90.0


def lowest_y_body(vertices, rr):
    return -(vertices[:, 1].min() - rr)


def lowest_y_clump(a, b, n, theta):
    x, r = clump_discs(a, b, n)
    y = rotate(np.stack([x, np.zeros(n)], axis=1), theta)[:, 1]
    return -(y - r).min()


# ---------------------------------------------------------------- 1. incline


class BodyIncline:
    """body20 (or a 1-vertex body disc) on a plane, gravity tilted by SLOPE.

    plane 'floor': a fixed long rectangle body (pair forces); 'wall': fix wall/body/polygon."""

    def __init__(self, work, theta0=THETA0, c_t_factor=1.0, dt=DT, disc=False, plane="floor", inset=False):
        self.work, self.theta0, self.c_t_factor, self.dt, self.disc, self.plane, self.inset = \
            work, theta0, c_t_factor, dt, disc, plane, inset
        shape = "body disc" if disc else f"body20{'in' if inset else ''} {np.degrees(theta0):+.0f}deg"
        self.name = f"{shape} {plane} c_t={c_t_factor:g}c_n" + (f" dt={dt:g}" if dt != DT else "")

    def build(self):
        m, rr = ellipse_mass(A, B), RR_FRAC * B
        if self.disc:
            r = np.sqrt(A * B)
            grain = disc_body(1, (0.0, r + GAP), r, m)
        else:
            verts = polygon_vertices(A, B, self.theta0, inset=rr if self.inset else 0.0)
            grain = ellipse_body(1, Ellipse((0.0, lowest_y_body(verts, rr) + GAP), self.theta0, A, B), self.inset)
        data = self.work / "incline_body.data"
        span = FLOOR_L / 2 + 100
        bodies = [grain, floor_body(2, rr)] if self.plane == "floor" else [grain]
        write_body_data(data, bodies, ((-span, span), (-FLOOR_H - 50, 1e5)), ntypes=len(bodies))
        lmp = lammps_instance()
        comm = f"cutoff {span}" if self.plane == "floor" else ""
        run_lines(lmp, [BODY_HEAD.format(boundary="f f p", nv=NV, data=data, comm=comm)] + self._lines(m)
                  + ["compute cb all body/local id 1 2 3", "thermo 0", "run 0 post no"])
        return lmp

    def _lines(self, m):
        c_n = damping_body(m)
        c_t = self.c_t_factor * c_n
        plane = [] if self.plane == "floor" else [
            f"fix 4 grain wall/body/polygon {KN:g} {c_n:.10g} {c_t:.10g} yplane 0.0 NULL"]
        return ["group grain id 1", *HUGE_BOX] + body_pair(c_n, c_t, MU) + plane + [
            f"timestep {self.dt}", "fix 1 grain nve/body", "fix 2 all enforce2d",
            f"fix 3 grain gravity {G} vector {np.sin(SLOPE):.15g} {-np.cos(SLOPE):.15g} 0"]

    def state(self, lmp):
        return body_state(lmp)

    def support(self, angle_deg):
        """Height of the centre above the plane when the rounded outline just touches it."""
        if self.disc:
            return np.sqrt(A * B)
        rr = RR_FRAC * B
        return lowest_y_body(polygon_vertices(A, B, np.radians(angle_deg), inset=rr if self.inset else 0.0), rr)

    def commands(self):
        floor = [f"plane: fixed rectangle body {FLOOR_L:g} x {FLOOR_H:g} (type 2, not integrated), top at y = 0"]
        return self._lines(ellipse_mass(A, B)) + (floor if self.plane == "floor" else [])


class ClumpIncline:
    """clumpN (or a single disc, n = 0) on fix wall/gran, gravity tilted by SLOPE."""

    def __init__(self, work, n, theta0=THETA0):
        self.work, self.n, self.theta0, self.dt = work, n, theta0, DT
        self.name = f"clump{n} {np.degrees(theta0):+.0f}deg wall/gran" if n else "granular disc"

    def build(self):
        m = ellipse_mass(A, B)
        if self.n:
            e = Ellipse((0.0, lowest_y_clump(A, B, self.n, self.theta0) + GAP), self.theta0, A, B)
            rows = clump_rows([e], self.n)
            write_rigid_infile(self.work / "incline.rigid", [e])
        else:
            r = np.sqrt(A * B)
            rows = [(0.0, r + GAP, r, 1)]
        data = self.work / "incline_discs.data"
        span = 1e6  # the disc rolls far; tumbling clumps bounce high
        write_disc_data(data, rows, ((-span, span), (-10.0, 1e5)))
        lmp = lammps_instance()
        run_lines(lmp, [DISC_HEAD.format(boundary="f f p", data=data, comm="")] + self._lines(m)
                  + [*TEMP_SPHERE, "thermo 0", "run 0 post no"])
        return lmp

    def _lines(self, m):
        n = max(self.n, 1)
        integrate = (f"fix 1 all rigid/small molecule infile {self.work / 'incline.rigid'}" if self.n
                     else "fix 1 all nve/sphere disc")
        return ["pair_style granular", f"pair_coeff * * {granular_model(m)}",
                "neigh_modify exclude molecule/intra all", *HUGE_BOX,
                f"set group all mass {m / n:.15g}", f"timestep {self.dt}", integrate, "fix 2 all enforce2d",
                f"fix 3 all wall/gran granular {granular_model(m)} yplane 0.0 NULL",
                f"fix 4 all gravity {G} vector {np.sin(SLOPE):.15g} {-np.cos(SLOPE):.15g} 0"]

    def state(self, lmp):
        return clump_state(lmp, max(self.n, 1))

    def support(self, angle_deg):
        """Height of the centre above the plane when the outline just touches it."""
        return lowest_y_clump(A, B, self.n, np.radians(angle_deg)) if self.n else np.sqrt(A * B)

    def commands(self):
        return self._lines(ellipse_mass(A, B))


def incline_models(work):
    """The incline runs, by name: both orientations (+30 deg tips over down-slope first)."""
    models = []
    for theta0 in (THETA0, -THETA0):
        models += [BodyIncline(work, theta0), BodyIncline(work, theta0, inset=True),
                   BodyIncline(work, theta0, plane="wall")]
        models += [ClumpIncline(work, n, theta0) for n in CLUMP_NS]
    models.insert(1, BodyIncline(work, c_t_factor=10.0, dt=DT / 10))  # stiffer viscous friction, smaller dt
    models += [BodyIncline(work, disc=True), ClumpIncline(work, 0)]
    return {m.name: m for m in models}


def settle_time(quick):
    return 100.0 if quick else 300.0


def run_incline(model, settle_time, report=None):
    """Release, settle for settle_time, then measure the creep over CREEP_STEPS steps.

    report(state) is called after every chunk (the child process prints it for its parent)."""
    lmp = model.build()
    traj = [model.state(lmp)]
    settle_steps = int(round(settle_time / model.dt))
    for chunk in np.diff(np.linspace(0, settle_steps, 31).round().astype(int)):  # 30 chunks
        lmp.command(f"run {chunk} post no")
        traj.append(model.state(lmp))
        if report:
            report(traj[-1])
    x0 = traj[-1]
    lmp.command(f"run {CREEP_STEPS} post no")
    x1 = model.state(lmp)
    traj.append(x1)
    lmp.close()
    creep, rotation = (x1[0] - x0[0]) / B, x1[2] - x0[2]
    return {"model": model.name, "dt": model.dt, "commands": model.commands(), "error": None,
            "rest": abs(creep) < 1e-2 and abs(rotation) < 0.1, "final_angle_deg": x1[2], "final_height": x1[1],
            "creep_over_b": creep, "rotation_in_window_deg": rotation, "distance": x1[0] - traj[0][0],
            # > 0: the grain ended partly inside the plane (a contact that let go of a vertex)
            "sunk_over_b": (model.support(x1[2]) - x1[1]) / B,
            "time": (settle_steps + CREEP_STEPS) * model.dt,
            "trajectory": [list(map(float, s)) for s in traj]}


def report_state(state):
    """Progress line of a child process (its parent keeps the last one if the child crashes)."""
    print(json.dumps({"state": list(map(float, state))}), flush=True)


def body_mu_check(work):
    """What mu does in this LAMMPS's body/rounded/polygon: a body disc at rest on the floor (no tilt).

    Its overlap times k_n over m g is 1 if mu acts as friction and 1 / (1 + mu) if mu scales the
    normal force (the implementation before the friction rework in the LAMMPS docs)."""
    out = {}
    for mu in (0.0, MU):
        m, r, rr = ellipse_mass(A, B), np.sqrt(A * B), RR_FRAC * B
        data = work / "mu_check.data"
        span = FLOOR_L / 2 + 100
        write_body_data(data, [disc_body(1, (0.0, r + GAP), r, m), floor_body(2, rr)],
                        ((-span, span), (-FLOOR_H - 50, 10 * A)), ntypes=2)
        lmp = lammps_instance()
        run_lines(lmp, [BODY_HEAD.format(boundary="f f p", nv=NV, data=data, comm=f"cutoff {span}"),
                        "group grain id 1", "neighbor 1.0 nsq"] + body_pair(damping_body(m), damping_body(m), mu)
                  + [f"timestep {DT}", "fix 1 grain nve/body", "fix 2 all enforce2d",
                     f"fix 3 grain gravity {G} vector 0 -1 0", "thermo 0", "run 20000 post no"])
        y = lmp.numpy.extract_atom("x")[np.argsort(lmp.numpy.extract_atom("id"))][0, 1]
        lmp.close()
        out[f"mu={mu:.4f}"] = (r - y) * KN / (m * G)  # the rounded surfaces touch at y = r
    out["expected_if_mu_scales_normal"] = 1 / (1 + MU)
    return out


def incline(work, quick):
    settle = settle_time(quick)
    rows = []
    for name in incline_models(work):
        res = run_child("incline", name, quick)
        if res.get("error"):  # crashed: keep what it reported, in the shape of a result row
            res.update({"dt": None, "rest": False, "final_angle_deg": None, "creep_over_b": None,
                        "distance": None, "trajectory": res["states"]})
        rows.append(res)
    return {"settle_time": settle, "exact_rest_angle_deg": -rest_angle_exact(A, B, SLOPE),
            "body_mu_check": body_mu_check(work),
            "ellipses": [r for r in rows if "disc" not in r["model"]],
            "discs": [r for r in rows if "disc" in r["model"]]}


def _fmt(v, spec):
    return format(v, spec) if v is not None else format("-", spec.rstrip("efg").split(".")[0] + "s")


def print_incline(res):
    print(f"\nIncline (thesis 5.2.1): a={A:g} b={B:g}, slope 25 deg, mu=tan 30, k=1e8, settle "
          f"{res['settle_time']:g} time units, then {CREEP_STEPS} steps; exact stable rest angle "
          f"{res['exact_rest_angle_deg']:.2f} deg")
    print(f"{'model':40s} {'dt':>6s} {'rest':>4s} {'angle deg':>9s} {'creep/b per 1e4':>15s} {'ok<1e-3':>7s} "
          f"{'sunk/b':>8s}  error")
    for r in res["ellipses"]:
        ok = "yes" if r["error"] is None and abs(r["creep_over_b"]) < CREEP_LIMIT else "no"
        print(f"{r['model']:40s} {_fmt(r['dt'], '6g')} {'yes' if r['rest'] else 'no':>4s} "
              f"{_fmt(r['final_angle_deg'], '9.2f')} {_fmt(r['creep_over_b'], '15.3e')} {ok:>7s} "
              f"{_fmt(r.get('sunk_over_b'), '8.4f')}  {r['error'] or ''}")
    print(f"{'equal-area disc (r = sqrt(ab))':40s} {'dt':>6s} {'time':>8s} {'distance':>12s} {'distance/b':>11s}")
    for r in res["discs"]:
        dist = r["distance"]
        print(f"{r['model']:40s} {_fmt(r['dt'], '6g')} {_fmt(r.get('time'), '8g')} {_fmt(dist, '12.4g')} "
              f"{_fmt(dist / B if dist is not None else None, '11.4g')}  {r['error'] or ''}")
    t = res["discs"][0].get("time") or 0.0
    m = ellipse_mass(A, B)
    print(f"  for reference, in {t:g}: rolling without slip (disc inertia) {G * np.sin(SLOPE) * t * t / 3:.4g}; "
          f"sliding at the viscous terminal speed m g sin / c_t {m * G * np.sin(SLOPE) / damping_body(m) * t:.4g}")
    mu = res["body_mu_check"]
    print(f"body/rounded/polygon mu check (body disc at rest on the floor, overlap k_n / m g): "
          + ", ".join(f"{k} {v:.4f}" for k, v in mu.items()))


# ---------------------------------------------------------------- 2. shape


SHAPE_SEED = 20250722


def random_pose(rng):
    """Two random ellipses, A at the origin, and a unit direction from A to B."""
    def one(centre):
        a = rng.uniform(10.0, 31.0)
        return Ellipse(centre, rng.uniform(0, np.pi), a, a / rng.uniform(1.2, 3.1))
    phi = rng.uniform(0, 2 * np.pi)
    return one((0.0, 0.0)), one((0.0, 0.0)), np.array([np.cos(phi), np.sin(phi)])


def placed(e, centre):
    return Ellipse(tuple(centre), e.theta, e.a, e.b)


def place_exact(ea, eb, u, depth, iters=60):
    """Centre distance s along u at which the exact depth of A and B(s) is ``depth`` (bisection)."""
    lo, hi = 0.0, ea.a + eb.a + 1.0  # deep overlap at 0, apart at hi
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if contact(ea, placed(eb, mid * u)).depth > depth:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


class BodyPair:
    """Two body20 (or body20in) particles, frictionless and undamped."""

    def __init__(self, work, inset=False):
        self.work, self.inset = work, inset
        self.name = "body20in" if inset else "body20"

    def build(self, lmp, ea, eb):
        data = self.work / "pair_body.data"
        write_body_data(data, [ellipse_body(1, ea, self.inset), ellipse_body(2, eb, self.inset)],
                        ((-150.0, 150.0), (-150.0, 150.0)))
        run_lines(lmp, [BODY_HEAD.format(boundary="f f p", nv=NV, data=data, comm="")] + body_pair(0.0, 0.0, 0.0)
                  + ["neighbor 5.0 bin", "thermo 0", "group b id 2"])
        self.key = np.array([1, 2])

    def move_b(self, lmp, centre):
        lmp.command(f"set atom 2 x {centre[0]:.15g} y {centre[1]:.15g}")


class ClumpPair:
    """Two clumpN particles (no rigid fix is needed for the forces of run 0), frictionless and undamped."""

    def __init__(self, work, n):
        self.work, self.n = work, n
        self.name = f"clump{n}"

    def build(self, lmp, ea, eb):
        data = self.work / "pair_clump.data"
        rows = clump_rows([ea, eb], self.n)
        write_disc_data(data, rows, ((-150.0, 150.0), (-150.0, 150.0)))
        run_lines(lmp, [DISC_HEAD.format(boundary="f f p", data=data, comm=""), "pair_style granular",
                        f"pair_coeff * * hooke {KN:g} 0.0 tangential linear_nohistory 0.0 0.0",
                        "neigh_modify exclude molecule/intra all", "neighbor 5.0 bin", "thermo 0",
                        "group b molecule 2"])
        self.key = np.array([r[3] for r in rows])
        self.b_centre = np.asarray(eb.centre, float)[:2]

    def move_b(self, lmp, centre):
        d = np.asarray(centre) - self.b_centre
        lmp.command(f"displace_atoms b move {d[0]:.15g} {d[1]:.15g} 0 units box")
        self.b_centre = np.asarray(centre, float)


def model_forces(lmp, model):
    lmp.command("run 0 post no")
    f = forces_by(lmp, model.key)
    return f[1], f[2]


def angle_deg(f, n):
    norm = np.linalg.norm(f)
    return float(np.degrees(np.arccos(np.clip(f @ n / norm, -1.0, 1.0)))) if norm > 0 else None


def model_overlap_position(lmp, model, u, s_start, target, iters=40):
    """Centre distance at which the model's overlap |F_B| / k_n is ``target`` (bracket, then bisect)."""
    def overlap(s):
        model.move_b(lmp, s * u)
        return np.linalg.norm(model_forces(lmp, model)[1]) / KN

    step = max(target, 1e-3)
    lo = s_start  # want overlap(lo) >= target, overlap(hi) < target
    while overlap(lo) < target:
        lo -= step
        step *= 2
    hi, step = s_start, max(target, 1e-3)
    while overlap(hi) >= target:
        hi += step
        step *= 2
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if overlap(mid) >= target:
            lo = mid
        else:
            hi = mid
    return lo


def shape_one(lmp, model, ea, eb, u):
    """Normal errors of one model for one pose: at exact depth 1e-3 b_min and at model overlap 1e-3 b_min."""
    target = 1e-3 * min(ea.b, eb.b)
    s = place_exact(ea, eb, u, target)
    ex = contact(ea, placed(eb, s * u))
    lmp.command("clear")
    model.build(lmp, ea, placed(eb, s * u))
    fa, fb = model_forces(lmp, model)
    out = {"exact_depth": ex.depth, "b_min": min(ea.b, eb.b), "err_b": angle_deg(fb, ex.normal),
           "err_minus_a": angle_deg(-fa, ex.normal), "overlap_model": float(np.linalg.norm(fb)) / KN}
    s_m = model_overlap_position(lmp, model, u, s, target)
    model.move_b(lmp, s_m * u)
    fa, fb = model_forces(lmp, model)
    ex_m = contact(ea, placed(eb, s_m * u))
    out.update({"at_model_overlap_err_b": angle_deg(fb, ex_m.normal),
                "at_model_overlap_err_minus_a": angle_deg(-fa, ex_m.normal),
                "at_model_overlap_exact_depth_over_bmin": ex_m.depth / min(ea.b, eb.b)})
    return out


SHAPE_MODELS = ["body20", "body20in"] + [f"clump{n}" for n in CLUMP_NS]


def shape_model(name, work):
    return ClumpPair(work, int(name[len("clump"):])) if name.startswith("clump") else BodyPair(work, name == "body20in")


def shape_run(name, work, quick):
    """All poses for one model (in a child process)."""
    npose = 40 if quick else 200
    rng = np.random.default_rng(SHAPE_SEED)
    poses = [random_pose(rng) for _ in range(npose)]
    model, lmp = shape_model(name, work), lammps_instance()
    rows = []
    for ea, eb, u in poses:
        rows.append(shape_one(lmp, model, ea, eb, u))
        report_state([len(rows)])
    lmp.close()
    return {"model": name, "poses": rows, "summary": shape_summary(rows)}


def shape(work, quick):
    res = {name: run_child("shape", name, quick) for name in SHAPE_MODELS}
    return {"n_poses": 40 if quick else 200, "seed": SHAPE_SEED, "models": res}


def _stats(values):
    v = np.array([x for x in values if x is not None], float)
    return {"n": int(v.size), "max": float(v.max()) if v.size else None,
            "median": float(np.median(v)) if v.size else None}


def shape_summary(rows):
    return {"contact_found": sum(r["err_b"] is not None for r in rows), "n": len(rows),
            "err_b": _stats([r["err_b"] for r in rows]),
            "err_minus_a": _stats([r["err_minus_a"] for r in rows]),
            "overlap_over_exact": _stats([r["overlap_model"] / r["exact_depth"] for r in rows]),
            "at_model_overlap_err_b": _stats([r["at_model_overlap_err_b"] for r in rows]),
            "at_model_overlap_err_minus_a": _stats([r["at_model_overlap_err_minus_a"] for r in rows]),
            "at_model_overlap_exact_depth_over_bmin":
                {**_stats([r["at_model_overlap_exact_depth_over_bmin"] for r in rows]),
                 "min": float(min(r["at_model_overlap_exact_depth_over_bmin"] for r in rows))}}


def _ok(max_err, all_found=True):
    """Normals accepted: every pose has a contact and the largest error is within NORMAL_LIMIT."""
    return "yes" if all_found and max_err is not None and max_err <= NORMAL_LIMIT else "no"


def print_shape(res):
    print(f"\nShape error: {res['n_poses']} random poses, a in [10,31], a/b in [1.2,3.1], friction 0, run 0")
    print("at EXACT depth 1e-3 b_min (normal = force on B; -F_A in brackets):")
    print(f"{'model':10s} {'contact':>8s} {'max err':>8s} {'median':>8s} {'[max -F_A]':>11s} "
          f"{'overlap/exact median':>21s} {'max':>9s} {'ok<1deg':>7s}")
    fmt = (lambda v: f"{v:8.3f}" if v is not None else f"{'-':>8s}")
    for name, r in res["models"].items():
        if r.get("error"):
            print(f"{name:10s} {r['error']}")
            continue
        s = r["summary"]
        print(f"{name:10s} {s['contact_found']:>4d}/{s['n']:<3d} {fmt(s['err_b']['max'])} {fmt(s['err_b']['median'])} "
              f"{fmt(s['err_minus_a']['max']):>11s} {fmt(s['overlap_over_exact']['median']):>21s} "
              f"{fmt(s['overlap_over_exact']['max']):>9s} {_ok(s['err_b']['max'], s['contact_found'] == s['n']):>7s}")
    print("at MODEL overlap |F_B|/k_n = 1e-3 b_min: normal error and the exact depth there (/ b_min):")
    print(f"{'model':10s} {'max err':>8s} {'median':>8s} {'[max -F_A]':>11s} {'depth min':>10s} "
          f"{'median':>8s} {'max':>8s} {'ok<1deg':>7s}")
    for name, r in res["models"].items():
        if r.get("error"):
            continue
        s = r["summary"]
        d = s["at_model_overlap_exact_depth_over_bmin"]
        print(f"{name:10s} {s['at_model_overlap_err_b']['max']:8.3f} {s['at_model_overlap_err_b']['median']:8.3f} "
              f"{s['at_model_overlap_err_minus_a']['max']:11.3f} {d['min']:10.4f} {d['median']:8.4f} {d['max']:8.4f} "
              f"{_ok(s['at_model_overlap_err_b']['max']):>7s}")


# ---------------------------------------------------------------- 3. cost


def lattice(nx, ny, a, b, squeeze, rng, noise_deg):
    """Stretched-hexagonal lattice: the affine image of touching discs of radius b, so aligned
    ellipses touch 6 neighbours; positions scaled by (1 - squeeze); returns ellipses and the box."""
    dx, dy = 2 * a * (1 - squeeze), np.sqrt(3) * b * (1 - squeeze)
    ells = [Ellipse(((i + 0.5 * (j % 2)) * dx, j * dy), np.radians(rng.uniform(-noise_deg, noise_deg)), a, b)
            for j in range(ny) for i in range(nx)]
    return ells, ((0.0, nx * dx), (0.0, ny * dy))


def cost_instance(kind, ells, box, work, dt=DT):
    """An instance with the assembly as ``kind``: 'disc', 'body20', 'body20in' or 'clumpN'."""
    m = ellipse_mass(A, B)
    lmp = lammps_instance()
    if kind.startswith("body20"):
        data = work / "cost_body.data"
        write_body_data(data, [ellipse_body(k + 1, e, kind == "body20in") for k, e in enumerate(ells)], box)
        c_n = damping_body(m)
        run_lines(lmp, [BODY_HEAD.format(boundary="p p p", nv=NV, data=data, comm="")] + body_pair(c_n, c_n, MU)
                  + ["neighbor 1.0 bin", f"timestep {dt}", "fix 1 all nve/body", "fix 2 all enforce2d"])
        return lmp
    if kind == "disc":
        rows = [(*e.centre, e.a, k + 1) for k, e in enumerate(ells)]  # ells are discs (a = b) here
        n, integrate = 1, "fix 1 all nve/sphere disc"
    else:
        n = int(kind[len("clump"):])
        rows = clump_rows(ells, n)
        write_rigid_infile(work / "cost.rigid", ells)
        integrate = f"fix 1 all rigid/small molecule infile {work / 'cost.rigid'}"
    data = work / "cost_discs.data"
    write_disc_data(data, rows, box)
    # serial: every body's atoms are local, so the default ghost cutoff suffices for fix rigid/small
    run_lines(lmp, [DISC_HEAD.format(boundary="p p p", data=data, comm=""), "pair_style granular",
                    f"pair_coeff * * {granular_model(m)}", "neigh_modify exclude molecule/intra all",
                    "neighbor 1.0 bin", f"set group all mass {m / n:.15g}", f"timestep {dt}", integrate,
                    "fix 2 all enforce2d", *TEMP_SPHERE, "thermo 0"])
    return lmp


def time_run(lmp, warm, steps):
    """Wall and CPU seconds of ``run steps`` after ``run warm``."""
    lmp.command(f"run {warm} post no")
    w0, c0 = time.perf_counter(), time.process_time()
    lmp.command(f"run {steps} post no")
    return time.perf_counter() - w0, time.process_time() - c0


COST_KINDS = ["disc", "body20", "body20in"] + [f"clump{n}" for n in CLUMP_NS]
COST_LATTICE, COST_SQUEEZE, COST_NOISE_DEG = (32, 32), 2e-3, 1.0
# dt = 0.01 is unstable in the dense assembly: discs reach v ~ 20 in 3000 steps (six stiff contacts each,
# tangential springs coupled to rotation) and clump10/20 blow up (several disc pairs per contact)
COST_DT = 0.0025


def cost_run(kind, work, quick):
    """Time one assembly (in a child process)."""
    warm, steps = (100, 500) if quick else (200, 2000)
    rng = np.random.default_rng(7)
    if kind == "disc":
        r_eq = np.sqrt(A * B)
        ells, box = lattice(*COST_LATTICE, r_eq, r_eq, COST_SQUEEZE, rng, 0.0)
    else:
        ells, box = lattice(*COST_LATTICE, A, B, COST_SQUEEZE, rng, COST_NOISE_DEG)
    lmp = cost_instance(kind, ells, box, work, COST_DT)
    natoms = lmp.get_natoms()
    lmp.command("run 0 post no")
    report_state([0])
    wall, cpu = time_run(lmp, warm, steps)
    lmp.close()
    n = len(ells)
    return {"model": kind, "atoms": natoms, "wall_us": 1e6 * wall / (n * steps), "cpu_us": 1e6 * cpu / (n * steps),
            "warmup_steps": warm, "steps": steps}


def cost(work, quick):
    rows = [run_child("cost", kind, quick) for kind in COST_KINDS]
    ref = rows[0]
    for r in rows:
        if not r.get("error") and not ref.get("error"):
            r["ratio_wall"] = r["wall_us"] / ref["wall_us"]
            r["ratio_cpu"] = r["cpu_us"] / ref["cpu_us"]
    return {"particles": COST_LATTICE[0] * COST_LATTICE[1], "lattice": list(COST_LATTICE), "dt": COST_DT,
            "squeeze": COST_SQUEEZE, "orientation_noise_deg": COST_NOISE_DEG,
            "warmup_steps": ref.get("warmup_steps"), "steps": ref.get("steps"),
            "load_average": os.getloadavg(), "rows": rows}


# ---------------------------------------------------------------- child processes

def incline_run(name, work, quick):
    """One incline model (in a child process)."""
    return run_incline(incline_models(work)[name], settle_time(quick), report=report_state)


CHILD_RUNS = {"incline": incline_run, "shape": shape_run, "cost": cost_run}


def run_child(part, name, quick, timeout=3600):
    """One run in a child process (this script with --child): a LAMMPS crash (segfault) is then a
    result ({"error": ..., "states": progress lines it printed}) instead of the end of the benchmark."""
    cmd = [sys.executable, __file__, "--child", part, name] + (["--quick"] if quick else [])
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    lines = [json.loads(ln) for ln in proc.stdout.splitlines() if ln.startswith("{")]
    states = [ln["state"] for ln in lines if "state" in ln]
    if proc.returncode == 0 and lines and "state" not in lines[-1]:
        return lines[-1]
    why = (f"killed by {signal.Signals(-proc.returncode).name}" if proc.returncode < 0
           else (proc.stderr.strip().splitlines() or [""])[-1])
    return {"model": name, "error": f"child exit code {proc.returncode}: {why}, after {len(states)} progress reports",
            "states": states}


def _child(part, name, quick):
    with tempfile.TemporaryDirectory() as tmp:
        result = CHILD_RUNS[part](name, Path(tmp), quick)
    print(json.dumps(result, default=float), flush=True)


def print_cost(res):
    print(f"\nCost: {res['particles']} particles, periodic, dt {res['dt']:g}, {res['steps']} steps after "
          f"{res['warmup_steps']}, "
          f"serial; load average {res['load_average'][0]:.2f} (other work may have been running)")
    print(f"{'model':8s} {'atoms':>6s} {'wall us/p-step':>15s} {'cpu us/p-step':>14s} {'x disc (wall)':>13s} "
          f"{'x disc (cpu)':>12s} {'ok<=5x':>6s}")
    for r in res["rows"]:
        if r.get("error"):
            print(f"{r['model']:8s} {r['error']}")
            continue
        print(f"{r['model']:8s} {r['atoms']:6d} {r['wall_us']:15.3f} {r['cpu_us']:14.3f} {r['ratio_wall']:13.2f} "
              f"{r['ratio_cpu']:12.2f} {'yes' if r['ratio_cpu'] <= 5 else 'no':>6s}")


# ---------------------------------------------------------------- main


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=["incline", "shape", "cost"], help="run one measurement")
    ap.add_argument("--quick", action="store_true", help="fewer poses, shorter runs (a few minutes)")
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)  # PART NAME: see run_child
    args = ap.parse_args(argv)
    if args.child:
        _child(*args.child, args.quick)
        return
    parts = [args.only] if args.only else ["incline", "shape", "cost"]
    OUT.mkdir(parents=True, exist_ok=True)
    out_file = OUT / ("results_quick.json" if args.quick else "results.json")
    results = json.loads(out_file.read_text()) if out_file.exists() else {}
    results["parameters"] = {"a": A, "b": B, "rho": RHO, "g": G, "slope_deg": 25.0, "mu": MU, "kn": KN, "kt": KT,
                             "dt": DT, "zeta": ZETA, "theta0_deg": float(np.degrees(THETA0)), "gap": GAP,
                             "polygon_vertices": NV, "rounding_radius_over_b": RR_FRAC, "delta_ua": DELTA_UA,
                             "clump_ns": list(CLUMP_NS), "quick": args.quick}
    printers = {"incline": print_incline, "shape": print_shape, "cost": print_cost}
    runners = {"incline": incline, "shape": shape, "cost": cost}
    with tempfile.TemporaryDirectory() as tmp:
        for part in parts:
            t0 = time.perf_counter()
            results[part] = runners[part](Path(tmp), args.quick)
            results[part]["seconds"] = time.perf_counter() - t0
            printers[part](results[part])
            out_file.write_text(json.dumps(results, indent=1, default=float))
    print(f"\nwrote {out_file}")


if __name__ == "__main__":
    main()
