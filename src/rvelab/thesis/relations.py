"""The thesis's statements as checked relations on result files: one :class:`Row` each.

A :class:`Row` is quantity | thesis | rvelab | holds | note; ``holds`` is True
or False where the thesis states a relation and None where it only reports a
number (or the quick size cannot show it: ``quick_checks`` are the relations
CI asserts on the quick variants). Values over several seeds are shown as
``mean (min-max, n seeds)``.
"""

import json
import tomllib
from pathlib import Path

import h5py
import numpy as np

from rvelab.thesis.rows import Row
from rvelab.thesis.fe2_relations import FE2_RELATIONS
from rvelab.thesis.structure_relations import STRUCTURE_RELATIONS

#: relations the quick variants can show (``rvelab thesis run --quick`` fails if one does not hold)
QUICK_CHECKS = ("bound_order", "at_rest", "residual_shear", "softer_in_shear", "fracture_softening", "fe2_equilibrium")


class Result:
    """One result file of a thesis example: its constraint groups as arrays, its scene and RVE summary."""

    partial = False  # D, P and S run one after the other: the report shows complete files only

    def __init__(self, path):
        self.path = Path(path)
        with h5py.File(self.path, "r") as h5:
            self.scene = tomllib.loads(h5.attrs["scene"])
            self.dimension = int(h5.attrs.get("dimension", 3))
            self.kind = str(h5.attrs.get("kind", "granular"))
            self.groups = {c: {k: h5[c][k][:] for k in h5[c] if k not in ("relaxation", "configuration")}
                           for c in "DPS" if c in h5}
            self.digest = "digest_of" in h5.attrs  # a stored digest (rvelab.thesis.stored), not a run's file
            # constraints refused at their setup, with the reason (rvelab.driver)
            self.refused = {c: str(h5.attrs[f"refused_{c}"]) for c in "DPS" if h5.attrs.get(f"refused_{c}")}
            stored = h5.attrs.get("summary")
        summary = self.path.with_suffix(".work") / "summary.json"  # written by the run beside its restarts
        if stored is not None:
            self.summary = json.loads(stored)
        else:
            self.summary = json.loads(summary.read_text()) if summary.exists() else {}

    @property
    def complete(self):
        """Every constraint the scene runs has every load step of its path (F = 1 included)."""
        from rvelab.loadpath import count_steps

        n = count_steps(self.scene["load"]) + 1
        return all(c in self.groups and len(self.groups[c]["F"]) >= n for c in self.scene["constraints"]["run"])

    @property
    def constraints(self):
        return list(self.groups)

    @property
    def n_compression(self):
        """Load steps up to the end of the compression (F = 1 is step 0)."""
        return int(self.scene["load"].get("compression_steps", 0))

    def shear_axes(self):
        load = self.scene["load"]
        if load["path"] == "triaxial_shear":
            return (0, 2) if self.dimension == 3 else (0, 1)
        if load["path"] == "proportional":  # the driven off-diagonal component of the final F
            final = np.reshape(load["final"], (3, 3))
            off = [(a, b) for a in range(3) for b in range(3) if a != b and final[a, b] != 0]
            return off[0] if off else (0, 1)
        i, j = self.scene["load"].get("shear_component", [1, 2])
        return i - 1, j - 1

    def x(self, c, kind):
        """The abscissa of a panel: -Delta F_11 (compression), the driven F_ij (shear) or Delta F_ab
        (``"dFab"``, e.g. ``"dF11"``)."""
        f = self.groups[c]["F"]
        if kind == "compression":
            return 1.0 - f[:, 0, 0]
        if kind.startswith("dF"):
            a, b = int(kind[2]) - 1, int(kind[3]) - 1
            return f[:, a, b] - float(a == b)
        i, j = self.shear_axes()
        return f[:, i, j]

    def relaxation(self, c, k):
        """(relaxation step, E_kin) after each chunk of load step ``k`` under ``c``."""
        with h5py.File(self.path, "r") as h5:
            if "relaxation" not in h5[c]:  # a digest keeps no histories
                return np.empty((0, 2))
            return h5[c]["relaxation"][f"{k:05d}"][:]

    def volume_density(self, c):
        """rho~ = |v_f| / |v| of constraint ``c`` at every load step (the grains are rigid: |v_f| is fixed),
        from the RVE's own solid fraction (a circular RVE's, not its packing cell's)."""
        v = self.groups[c]["volume"]
        s = self.summary
        phi = s.get("packing_fraction_rve", s.get("packing_fraction", 1.0))
        return phi * s.get("volume", v[0]) / v

    def at(self, c, key, k):
        """Dataset ``key`` of constraint ``c`` at load step ``k``."""
        return self.groups[c][key][k]

    def phase(self, kind):
        k = self.n_compression
        return slice(0, k + 1) if kind == "compression" else slice(k, None)


def _fmt(values, digits=4):
    v = np.atleast_1d(np.asarray(values, dtype=float))
    if len(v) == 1:
        return f"{v[0]:.{digits}g}"
    return f"{v.mean():.{digits}g} ({v.min():.{digits}g}-{v.max():.{digits}g}, {len(v)} seeds)"


def _all(results, f):
    return [f(r) for r in results]


# -- relations of one example (``results``: its runs, one per seed) --------------------------------
def counts(results):
    rows = []
    s = [r.summary for r in results if r.summary]
    if not s:
        return [Row("counts", "", "no RVE summary next to the result", None)]
    thesis = s[0].get("thesis", {})
    for key in ("atoms", "frame", "links"):
        if key in thesis:
            rows.append(Row(f"particles: {key}", str(thesis[key]), _fmt([x[key] for x in s]), None,
                            "the thesis's packings cannot be rebuilt: counts scatter with the seed"))
    phi = [x["packing_fraction"] for x in s]
    if "packing_fraction" in thesis:
        rows.append(Row("volume density rho~ (frame particles cut by V)", str(thesis["packing_fraction"]),
                        _fmt(phi), None))
    elif "porosity" in thesis:
        rows.append(Row("porosity", str(thesis["porosity"]), _fmt([1 - p for p in phi]), None))
    if "volume" in thesis:
        rows.append(Row("|V|", f"{thesis['volume']:.8g}", _fmt([x["volume"] for x in s], 8), None))
    return rows


def bound_order(results):
    """D >= P >= S on |sigma_11|, |sigma_22| (3D: |sigma_33|) and the driven shear stress."""
    rows = []
    if len(results[0].constraints) < 2:
        return [Row("bound order", "D >= P >= S", f"only {results[0].constraints} ran", None)]
    i, j = results[0].shear_axes()
    comps = [(0, 0), (2, 2) if results[0].dimension == 3 else (1, 1), (i, j)]
    for a, b in comps:
        fractions, ends = [], []
        for r in results:
            cs = [c for c in "DPS" if c in r.groups]
            s = np.array([np.abs(r.groups[c]["sigma"][1:, a, b]) for c in cs])
            ok = np.all(s[:-1] >= s[1:], axis=0)
            fractions.append(ok.mean())
            k = r.n_compression - 1
            peak = int(np.argmax(np.abs(r.groups[cs[0]]["F"][1:, i, j])))  # the end of a monotone path
            ends.append(bool(ok[peak]) and (bool(ok[k]) if (a, b) != (i, j) else True))
        rows.append(Row(f"bound order on |sigma_{a + 1}{b + 1}|", "D >= P >= S along the path",
                        f"holds at {_fmt(np.array(fractions) * 100, 3)} % of the load steps", all(ends),
                        "checked at the end of compression and at the largest shear"))
    return rows


def bound_order_driven(results):
    """D >= P >= S on the driven shear stress only: reported where the thesis states no bounds (the MD
    lattices of 10.2; a triangular patch's P links only part of its zig-zag sides, doc/builders.md)."""
    rows = bound_order(results)
    i, j = results[0].shear_axes()
    return [r for r in rows if r.quantity.endswith(f"|sigma_{i + 1}{j + 1}|")] or rows


def at_rest(results):
    """Mean kinetic energy back to (tol times) zero at the end of each load step."""
    frac = [np.mean([np.mean(g["converged"][1:]) for g in r.groups.values()]) for r in results]
    tol = results[0].scene.get("relax", {}).get("tol", 1e-8)
    return [Row("E_kin / E_kin,max at the end of each load step", f"<= tol = {tol:g}",
                f"met at {_fmt(np.array(frac) * 100, 4)} % of the load steps", bool(min(frac) == 1.0))]


def equilibrium(results):
    """The unbalanced force the thesis's criterion leaves (not in the thesis)."""
    rows = []
    for c in results[0].constraints:
        u = [r.groups[c]["unbalanced_force"][1:] for r in results if "unbalanced_force" in r.groups.get(c, {})]
        if not u:
            continue
        u = [x[np.isfinite(x)] for x in u]
        rows.append(Row(f"unbalanced-force ratio at the end of a load step, {c}", "not reported",
                        f"median {_fmt([np.median(x) for x in u], 2)}, largest {_fmt([x.max() for x in u], 2)}",
                        None, "mean resultant on bulk particles over the mean contact force"))
    return rows


def dilatancy(results):
    """Under S the volume density falls once the shear starts (the thesis's 'void ratio decreases' is a misprint)."""
    if "S" not in results[0].groups:
        return []
    start = np.array([r.volume_density("S")[r.n_compression] for r in results])
    end = np.array([r.volume_density("S")[-1] for r in results])
    return [Row("S: volume density at the start / end of the shear", "falls: dilatancy (Fig. 55b; the printed "
                "'the void ratio decreases' is a misprint: it increases)", f"{_fmt(start, 6)} -> {_fmt(end, 6)}",
                bool(np.all(end < start)))]


def residual_shear(results):
    """Sawtooth: negative sigma_12 after unloading to F_12 = 0 (5.3.2)."""
    rows = []
    for c in results[0].constraints:
        vals = []
        for r in results:
            g = r.groups[c]
            i, j = r.shear_axes()
            f = g["F"][:, i, j]
            k = r.n_compression
            back = [n for n in range(k + 2, len(f)) if f[n] == 0.0]
            vals.append(g["sigma"][back[0], i, j] if back else np.nan)
        rows.append(Row(f"{c}: sigma_12 back at F_12 = 0", "negative (residual stress)", _fmt(vals),
                        bool(np.all(np.array(vals) < 0))))
    return rows


def coordination(results):
    k = results[0].n_compression
    return [Row(f"{c}: coordination number at the start / end of the shear", "Figs. 55a (3D)",
                f"{_fmt([r.at(c, 'coordination', k) for r in results], 3)} -> "
                f"{_fmt([r.at(c, 'coordination', -1) for r in results], 3)}", None)
            for c in results[0].constraints]


def jamming(results):
    """Is the RVE jammed when the shear starts: its stress and the frame particles without contacts (the
    coordination is in :func:`coordination`)."""
    k = results[0].n_compression
    rows = []
    for c in results[0].constraints:
        loose = [r.at(c, "frame_without_contacts", k) for r in results if "frame_without_contacts" in r.groups[c]]
        rows.append(Row(f"{c}: at the start of the shear: sigma_11, frame particles without contact",
                        "not stated (rho~ 0.50-0.52 is below random loose packing)",
                        f"{_fmt([r.at(c, 'sigma', k)[0, 0] for r in results], 3)}, "
                        f"{_fmt(loose, 3) if loose else '-'}", None,
                        "sigma != 0 with coordination near 4 (frictional isostatic) marks a jammed packing"))
    return rows


def _flattening(x, y, ratio=0.5):
    """The first x past the first fifth of the path where the secant slope over one step falls below
    ``ratio`` times the mean slope of the first half (None if it does not)."""
    slope = np.diff(y) / np.diff(x)
    half = max(len(slope) // 2, 1)
    initial = np.mean(slope[:half])
    low = [k for k in range(len(slope) // 5, len(slope)) if abs(slope[k]) < ratio * abs(initial)]
    return float(x[low[0] + 1]) if low else None


def elastic_limit(results):
    """Where sigma_13 against F13 flattens (10.1.1: Cu at F13 ~ 0.23, the other metals stay elastic)."""
    rows = []
    i, j = results[0].shear_axes()
    metal = results[0].scene.get("potential", {}).get("parameters", "")
    for c in results[0].constraints:
        ends = [_flattening(r.x(c, "shear"), r.groups[c]["sigma"][:, i, j]) for r in results]
        text = ", ".join("none up to the end" if e is None else f"F{i + 1}{j + 1} = {e:.3g}" for e in ends)
        if metal == "Cu":
            holds = all(e is not None and 0.18 <= e <= 0.25 for e in ends)
            thesis = "flattens near F13 = 0.23: the end of the elastic range (Fig. 81a)"
        else:
            holds = None
            thesis = "elastic to F13 = 0.25 (Fig. 81a)"
        rows.append(Row(f"{c}: sigma_{i + 1}{j + 1} flattens (step slope < 1/2 of the first half's)", thesis,
                        text, holds))
    return rows


def _peak(r, c, a, b, kind):
    """(x at the largest sigma_ab, sigma_ab there, sigma_ab at the end, its error bar there) of one run."""
    y = r.groups[c]["sigma"][:, a, b]
    err = r.groups[c]["sigma_err"][:, a, b] if "sigma_err" in r.groups[c] else np.zeros_like(y)
    k = int(np.argmax(y))
    return float(r.x(c, kind)[k]), float(y[k]), float(y[-1]), float(max(err[k], err[-1]))


def fracture_softening(results):
    """10.2.4: sigma_11 kinks and drops once the cracks open (near Delta F11 = 0.11), then softens."""
    rows = []
    for c in results[0].constraints:
        peaks = [_peak(r, c, 0, 0, "dF11") for r in results]
        text = ", ".join(f"peak {y:.4g} at ΔF11 = {x:.3g}, end {e:.4g}" for x, y, e, _ in peaks)
        rows.append(Row(f"{c}: sigma_11 peak and drop", "kink and drop near ΔF11 = 0.11, softening after (Fig. 93a)",
                        text, all(e < y - 3 * err and k < 0.25 for k, y, e, err in peaks),
                        "holds: a peak inside the path and a drop beyond 3 error bars"))
    return rows


def void_yield(results):
    """10.2.3: where sigma_13 peaks (partial dislocations from the void at F13 = 0.15-0.17, Fig. 88)."""
    rows = []
    for c in results[0].constraints:
        peaks = [_peak(r, c, 0, 2, "shear") for r in results]
        text = ", ".join(f"largest {y:.4g} at F13 = {x:.3g}, end {e:.4g}" for x, y, e, _ in peaks)
        rows.append(Row(f"{c}: sigma_13 largest and at the end", "dislocations start at F13 = 0.15-0.17 (Figs. 88-89)",
                        text, None))
    return rows


def steepens_after(results, at=0.15):
    """10.2.1: sigma_12 steepens once the defect has left through the surface (F12 ~ 0.15)."""
    rows = []
    i, j = results[0].shear_axes()
    for c in results[0].constraints:
        ratios = []
        for r in results:
            x, y = r.x(c, "shear"), r.groups[c]["sigma"][:, i, j]
            k = int(np.searchsorted(x, at))
            before, after = (y[k] - y[0]) / (x[k] - x[0]), (y[-1] - y[k]) / (x[-1] - x[k])
            ratios.append(after / before)
        rows.append(Row(f"{c}: slope of sigma_{i + 1}{j + 1} after / before F{i + 1}{j + 1} = {at}",
                        "> 1: steeper once the defect has reached the surface (Fig. 84)", _fmt(ratios, 3),
                        bool(np.all(np.array(ratios) > 1))))
    return rows


RELATIONS = {f.__name__: f for f in (counts, bound_order, at_rest, equilibrium, dilatancy, residual_shear,
                                      coordination, jamming, elastic_limit, fracture_softening, void_yield,
                                      steepens_after, bound_order_driven)} | STRUCTURE_RELATIONS | FE2_RELATIONS



def criteria(thesis, equilibrium):
    """The thesis's criterion (E_kin / E_kin,max <= tol under its damping schedule) against static
    equilibrium (unbalanced-force ratio <= unbalanced_tol under Cundall's damping), same seed: the stresses,
    the coordination and the cost."""
    rows = []
    i, j = thesis.shear_axes()
    tol = equilibrium.scene["relax"].get("unbalanced_tol", 1e-3)
    for c in thesis.constraints:
        if c in equilibrium.refused:
            rows.append(Row(f"{c}: equilibrium run", "", "refused at its setup", None, equilibrium.refused[c]))
        if c not in equilibrium.groups:
            continue
        n = min(len(thesis.groups[c]["F"]), len(equilibrium.groups[c]["F"]))
        k = thesis.n_compression
        for (a, b), at, label in (((0, 0), k, "end of compression"), ((i, j), n - 1, "last step run")):
            st, se = thesis.at(c, "sigma", at)[a, b], equilibrium.at(c, "sigma", at)[a, b]
            rows.append(Row(f"{c}: sigma_{a + 1}{b + 1} at the {label}, thesis's criterion / equilibrium",
                            "not compared", f"{st:.4g} / {se:.4g}", None,
                            f"differ by {abs(st - se) / max(abs(st), abs(se), 1e-300) * 100:.3g} % of the larger"))
        rows.append(Row(f"{c}: coordination at the end of compression, thesis's criterion / equilibrium", "",
                        f"{thesis.at(c, 'coordination', k):.3g} / {equilibrium.at(c, 'coordination', k):.3g}", None))
        g = equilibrium.groups[c]
        u = g["unbalanced_force"][1:n]
        # steps that ended as a granular gas (rvelab.relax, gas_coordination) have no ratio to reach
        gas = (g["unjammed"][1:n] == 1) if "unjammed" in g else np.zeros(len(u), dtype=bool)
        worst = f"{np.nanmax(u[~gas]):.2g}" if (~gas).any() else "-"
        rows.append(Row(f"{c}: equilibrium run: relaxation steps per load step (mean), largest unbalanced ratio "
                        f"of the jammed steps, steps ended as a gas",
                        f"<= {tol:g}", f"{np.mean(g['relax_steps'][1:n]):.4g} "
                        f"(thesis's criterion: {np.mean(thesis.groups[c]['relax_steps'][1:n]):.4g}), "
                        f"{worst}, {int(gas.sum())} of {len(u)}",
                        bool(np.all(u[~gas] <= tol)),
                        "a gas: bulk coordination below gas_coordination, no static load-bearing state"
                        if gas.any() else ""))
    return _named(rows, "criteria")


# -- relations between two examples ------------------------------------------------------------------
def _end_of_compression(results, c, a=0):
    return [abs(r.groups[c]["sigma"][r.n_compression, a, a]) for r in results]


def stiffer_in_compression_larger(larger, smaller):
    a = 1 if larger[0].dimension == 2 else 0
    rows = []
    for c in larger[0].constraints:
        big, small = _end_of_compression(larger, c, a), _end_of_compression(smaller, c, a)
        rows.append(Row(f"{c}: |sigma_{a + 1}{a + 1}| at the end of compression, larger / smaller RVE",
                        "larger RVE stiffer (5.3.3)", f"{_fmt(big)} / {_fmt(small)}",
                        bool(np.mean(big) > np.mean(small))))
    return rows


def stiffer_in_compression_smaller(larger, smaller):
    rows = []
    for c in larger[0].constraints:
        big, small = _end_of_compression(larger, c), _end_of_compression(smaller, c)
        rows.append(Row(f"{c}: |sigma_11| at the end of compression, larger / smaller RVE",
                        "smaller RVE stiffer (5.4.1, Fig. 53a)", f"{_fmt(big)} / {_fmt(small)}",
                        bool(np.mean(small) > np.mean(big))))
    return rows


def _gap(results):
    i, j = results[0].shear_axes()
    out = []
    for r in results:
        s = {c: abs(r.groups[c]["sigma"][-1, i, j]) for c in "DPS"}
        out.append((s["D"] - s["S"]) / s["P"])
    return out


def narrower_gap_larger(larger, smaller):
    big, small = _gap(larger), _gap(smaller)
    return [Row("(|sigma_13^D| - |sigma_13^S|) / |sigma_13^P| at the end, larger / smaller RVE",
                "narrower for the larger RVE (5.4.1)", f"{_fmt(big)} / {_fmt(small)}",
                bool(np.mean(big) < np.mean(small)))]


def coordination_converges(larger, smaller):
    rows = []
    for c in larger[0].constraints:
        k0, k1 = larger[0].n_compression, -1
        d0 = abs(np.mean([r.groups[c]["coordination"][k0] for r in larger])
                 - np.mean([r.groups[c]["coordination"][k0] for r in smaller]))
        d1 = abs(np.mean([r.groups[c]["coordination"][k1] for r in larger])
                 - np.mean([r.groups[c]["coordination"][k1] for r in smaller]))
        rows.append(Row(f"{c}: |z_larger - z_smaller| at the start / end of the shear",
                        "converge in shear (Fig. 55a)", f"{d0:.3g} -> {d1:.3g}", bool(d1 < d0)))
    return rows


COMPARE = {f.__name__: f for f in (stiffer_in_compression_larger, stiffer_in_compression_smaller,
                                    narrower_gap_larger, coordination_converges)}


# -- relations between two groups of examples ---------------------------------------------------------
def softer_in_shear(softer, stiffer):
    """10.1.1: Al and Pb the softest, Ag, Au and Cu stiffer in sigma_13 (``softer``, ``stiffer``: {example
    name: its results}); compared at the end of the path and as the mean slope over its first fifth."""
    rows = []
    first = next(iter(softer.values()))[0]
    i, j = first.shear_axes()

    def measures(results, c):
        r = results[0]
        x, y = r.x(c, "shear"), r.groups[c]["sigma"][:, i, j]
        k = max(len(x) // 5, 1)
        return y[-1], (y[k] - y[0]) / (x[k] - x[0])

    for c in first.constraints:
        for n, label in ((0, f"sigma_{i + 1}{j + 1} at the end"), (1, f"d sigma_{i + 1}{j + 1} / dF over the first fifth")):
            soft = {name.split("-")[2]: measures(res, c)[n] for name, res in softer.items()}
            stiff = {name.split("-")[2]: measures(res, c)[n] for name, res in stiffer.items()}
            text = ", ".join(f"{m} {v:.4g}" for m, v in {**soft, **stiff}.items())
            rows.append(Row(f"{c}: {label} (bar)", "Al, Pb softest; Ag, Au, Cu stiffer (10.1.1)", text,
                            bool(max(map(abs, soft.values())) < min(map(abs, stiff.values())))))
    return rows


GROUP_COMPARE = {f.__name__: f for f in (softer_in_shear,)}


def rows_of(example, results):
    """Every row of ``example``'s table from its ``results`` (one :class:`Result` per seed)."""
    out = []
    for name in example.relations:
        out += _named(RELATIONS[name](results), name)
    return out


def compare_groups(relation, first, second):
    """The rows of a relation between two groups of examples (:data:`rvelab.thesis.examples.GROUPS`)."""
    return _named(GROUP_COMPARE[relation](first, second), relation)


def compare(relation, larger, smaller):
    """The rows of a relation between two examples (:data:`rvelab.thesis.examples.COMPARISONS`)."""
    return _named(COMPARE[relation](larger, smaller), relation)


def _named(rows, name):
    for row in rows:
        row.relation = name
    return rows
