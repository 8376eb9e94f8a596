"""The thesis's FE² statements (6.3) as checked relations on FE² result files: one Row each.

:class:`FE2Result` reads an FE² result file (or its digest) with the attributes
the report uses for every example (scene, groups, constraints, complete, kind);
the relations take the runs of one example (one per seed) as the chapters 5 and
10 ones do.
"""

import tomllib
from pathlib import Path

import h5py
import numpy as np

from rvelab.thesis.rows import Row

GROUP = "fe2"
_RAW = ("rve_positions",)  # particle states: left out of the arrays (and of a digest)


class FE2Result:
    """One FE² result file: the load-step arrays of ``/fe2``, the mesh, the scene."""

    kind, dimension, summary = "fe2", 2, {}

    def __init__(self, path):
        self.path = Path(path)
        with h5py.File(self.path, "r") as h5:
            self.scene = tomllib.loads(h5.attrs["scene"])
            self.groups = {GROUP: {k: h5[GROUP][k][()] for k in h5[GROUP] if k not in _RAW}} if GROUP in h5 else {}
            self.mesh = {k: h5["mesh"][k][()] for k in h5["mesh"]} if "mesh" in h5 else {}
            self.digest = "digest_of" in h5.attrs

    @property
    def complete(self):
        g = self.groups.get(GROUP)
        return g is not None and len(g["F"]) >= self.scene["macro"]["load_steps"] + 1

    @property
    def partial(self):
        """Short of the end (stopped, or still to be resumed) but with a load step past the start:
        the report shows it, every row naming how far it got."""
        g = self.groups.get(GROUP)
        return not self.complete and g is not None and len(g["F"]) >= 2

    def extent(self):
        """'', or for a partial run the note of how far it got."""
        if not self.partial:
            return ""
        return f"partial run: load steps 0-{len(self.data['F']) - 1} of {self.scene['macro']['load_steps']}"

    @property
    def constraints(self):
        return list(self.groups)

    @property
    def data(self):
        return self.groups[GROUP]


def _peak(r):
    load = r.data["load"]
    k = int(np.argmax(load))
    return k, load


def fe2_peak(results):
    """6.3.1: the load-displacement curve has its maximum at about d = 1.4 (Fig. 60a)."""
    rows = []
    for r in results:
        k, load = _peak(r)
        d = -r.data["displacement"]
        step = abs(r.scene["macro"]["displacement"]) / r.scene["macro"]["load_steps"]
        inside = 0 < k < len(load) - 1
        rows.append(Row("top displacement at the load peak", "about 1.4 of 4.0 (Fig. 60a)",
                        f"{d[k]:.3g} (load {load[k]:.4g}; load step {k} of {len(load) - 1})",
                        None if r.partial else bool(inside),  # a later step may pass it
                        "; ".join(filter(None, (f"a peak inside the path; one load step is {step:.3g}",
                                                r.extent())))))
    return rows


def fe2_drop(results):
    """6.3.1: after the peak the load drops considerably as the microstructures rearrange."""
    rows = []
    for r in results:
        k, load = _peak(r)
        drop = (load[k] - load[-1]) / load[k]
        holds = bool(k < len(load) - 1 and drop > 0.1)
        rows.append(Row("load drop from the peak to the end", "drops considerably (Figs. 60a, 61)",
                        f"{100 * drop:.1f} %", None if r.partial else holds,  # its peak may yet be passed
                        "; ".join(filter(None, ("holds: more than 10 %", r.extent())))))
    return rows


def path_floors(r):
    """The path floor of every load step of result ``r`` (rvelab.fe2.path_floor): the file's, or for a file
    written before it was recorded, from its F under the scene's ``[coupling] strain_rate``; None without."""
    g = r.data
    if "path_floor" in g:
        return np.asarray(g["path_floor"], dtype=float)
    cap = r.scene["coupling"].get("strain_rate", 0)
    if not cap > 0 or "F" not in g:
        return None
    from rvelab.fe2.path_floor import rve_path_floor

    F = np.asarray(g["F"])
    return np.array([0.0] + [rve_path_floor(a, b, cap).sum() for a, b in zip(F[:-1], F[1:])])


def fe2_effort(results):
    """Fig. 60b: the relaxation steps per load step vary considerably; ours per scheme, with the floor."""
    rows = []
    for r in results:
        g, n = r.data, len(r.data["F"][0])
        it, micro = g["macro_iterations"][1:], g["micro_steps"][1:] / n
        text = (f"macro iterations {int(it.min())}-{int(it.max())} (mean {it.mean():.0f}); micro steps per RVE "
                f"{micro.min():.0f}-{micro.max():.0f} ({r.scene['coupling']['scheme']})")
        if "floor_steps" in g and g["floor_steps"][1:].sum() > 0:
            text += f"; {g['micro_steps'][1:].sum() / g['floor_steps'][1:].sum():.2f} x the floor"
        path = path_floors(r)
        if path is not None and path[1:].sum() > 0:
            text += f"; {g['micro_steps'][1:].sum() / path[1:].sum():.2f} x the path floor"
        rows.append(Row("relaxation steps per load step", "vary considerably; > 430 without adaptive damping "
                        "(Fig. 60b)", text, None))
    return rows


def fe2_equilibrium(results):
    """Every load step ends in equilibrium: |r| <= residual_tol |f_int| on the free dofs, recomputed from
    the stored stresses."""
    from rvelab.fe2.problems import make_problem

    rows = []
    for r in results:
        problem = make_problem(r.scene["macro"])
        free = np.setdiff1d(np.arange(problem.mesh.ndofs), problem.prescribed)
        ratios = []
        for k in range(1, len(r.data["P"])):
            fint = problem.mesh.internal_force(r.data["P"][k])
            res = problem.external(k) - fint
            ratios.append(np.linalg.norm(res[free]) / max(np.linalg.norm(fint), np.finfo(float).tiny))
        tol = r.scene["macro"].get("residual_tol", 1e-3)
        worst = max(ratios, default=0.0)
        rows.append(Row("largest |r| / |f_int| at a load step's end", "static equilibrium (the relaxation's aim)",
                        f"{worst:.2e} (tolerance {tol:g})", bool(worst <= tol * (1 + 1e-9)
                                                                  and np.all(r.data["converged"][1:] == 1))))
    return rows


def fe2_contacts(results):
    """6.3.2: about 230 000 contacts are evaluated in each relaxation step (all RVEs)."""
    rows = []
    for r in results:
        g, n = r.data, len(r.data["F"][0])
        if "rve_contacts" not in g:
            continue
        first, last = g["rve_contacts"][0].mean(), g["rve_contacts"][-1].mean()
        rows.append(Row("contacts per relaxation step, all RVEs", "about 230 000 (6.3.2)",
                        f"{first * n:.0f} at the start, {last * n:.0f} at the end ({first:.0f} and {last:.0f} per "
                        f"stored RVE, {n} RVEs)", None))
    return rows


def fe2_friction_angle(results):
    """6.3.2: the mobilised friction angle of shf03 (Desrues & Viggiani), about 33 degrees (Figs. 65-66)."""
    rows = []
    for r in results:
        g = r.data
        if "friction_angle" not in g:
            continue
        k = int(np.argmax(g["friction_angle"]))
        rows.append(Row("largest mobilised friction angle phi_m", "about 33 deg (shf03, Fig. 66)",
                        f"{g['friction_angle'][k]:.1f} deg at -ln(H/H0) = {g['axial_strain'][k]:.3g}", None,
                        "the peak of t/s; a peak inside the path if it is not the last step"
                        if k == len(g["friction_angle"]) - 1 else ""))
    return rows


def fe2_band(results):
    """6.3.2: the localised zone develops where the friction is reduced (Fig. 64): the macro rotation in the
    weak band's elements against the others at the end."""
    from rvelab.fe2.measures import rotation_angle

    rows = []
    for r in results:
        weak = r.mesh.get("weak")
        if weak is None or not weak.any() or weak.all():
            continue
        angle = np.abs(rotation_angle(r.data["F"][-1]))
        inside, outside = angle[weak == 1].mean(), angle[weak == 0].mean()
        rows.append(Row("macro rotation in the weak band / elsewhere, at the end", "the band develops where the "
                        "friction is reduced (Fig. 64)", f"{np.degrees(inside):.3g} / {np.degrees(outside):.3g} deg",
                        bool(inside > outside)))
    return rows


def fe2_unjammed(results):
    """RVEs that carry no stress at a load step's end: cohesionless grains jammed at the confining pressure
    come apart under an extension of the order of their jam strain (about 3e-4 for the thesis's law)."""
    rows = []
    for r in results:
        P = r.data["P"]
        stressless = stressless_rves(P)
        free = stressless.sum(axis=1)
        k = int(np.argmax(free))
        rows.append(Row("RVEs without stress (come apart) at a load step's end", "not reported",
                        f"at most {int(free[k])} of {P.shape[1]} (load step {k}); {int((free > 0).sum())} load "
                        f"steps with any" + _within_elements(stressless, r.mesh), None))
    return rows


def stressless_rves(P):
    """(load steps, RVEs): whether each RVE's P (load steps, RVEs, 3, 3) is below 1e-6 of the step's largest."""
    P = np.abs(np.asarray(P))
    return P.max(axis=(2, 3)) <= 1e-6 * P.max(axis=(1, 2, 3))[:, None]


def _within_elements(stressless, mesh):
    """Where in their elements the stressless RVEs sit, for elements of several sampling points: a point
    without stiffness among stiff ones leaves zero-energy modes in its element (doc/fe2.md)."""
    elements = len(mesh.get("triangles", ()))
    per = stressless.shape[1] // elements if elements else 1
    if per < 2 or not stressless.any():
        return ""
    counts = np.bincount(np.nonzero(stressless)[1] % per, minlength=per)
    return (f"; over all load steps, {' / '.join(str(int(c)) for c in counts)} at sampling point "
            f"{' / '.join(str(i + 1) for i in range(per))} of their element")


FE2_RELATIONS = {f.__name__: f for f in (fe2_peak, fe2_drop, fe2_effort, fe2_equilibrium, fe2_contacts,
                                         fe2_friction_angle, fe2_band, fe2_unjammed)}
