"""``rvelab thesis report``: doc/thesis.md and its figures from the examples' result files.

Per example: the run (seeds, wall time per constraint), one table
(quantity | thesis | rvelab | holds | note, :mod:`rvelab.thesis.relations`) and
one figure with the thesis's panels in its axes and signs, D/P/S overlaid as
lines (no markers: the paths have up to 1 100 load steps), the legend above the
panels, and below each panel the same curves each divided by its own largest
value, so a constraint whose stress is 20 times another's does not flatten it;
then the coordination number, the relaxation steps per load step and E_kin
in time at the turn to shear (Figs. 37, 49, 55a), the unbalanced-force ratio,
and under S the volume density (Fig. 55b); for 2D examples the roses of
Fig. 38 (:func:`rvelab.plot_grains.plot_roses`).
"""

from pathlib import Path

import numpy as np

from rvelab.thesis.examples import BY_NAME, COMPARISONS, EXAMPLES, GROUPS
from rvelab.thesis.fe2_relations import FE2Result
from rvelab.thesis.figure_style import COLORS, finish
from rvelab.thesis.relations import Result, compare, compare_groups, criteria, rows_of
from rvelab.thesis.runs import equilibrium_file, result_files, status
from rvelab.thesis.stored import between_key



def _label(p, r):
    sign = "-" if p.sign < 0 else ""
    i, j = r.shear_axes()
    x = "-ΔF̄11" if p.x == "compression" else f"F̄{i + 1}{j + 1}"
    return f"Fig. {p.figure}: {sign}σ̄{p.i + 1}{p.j + 1} against {x}", x


def figure(example, results, png):
    """The example's figure from its first result (seed) file; returns ``png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = results[0]
    if r.kind == "fe2":  # load-displacement, deformed mesh, relaxation effort, Roscoe, RVEs (Figs. 59-66)
        from rvelab.fe2.plot import plot_fe2

        Path(png).parent.mkdir(parents=True, exist_ok=True)
        return plot_fe2(r.path, png)
    if r.kind == "atomistic":
        from rvelab.thesis.md_figures import md_figure

        return md_figure(example, results, png)
    panels = list(example.panels)
    extra = 3 if "S" in r.groups else 2
    ncol = len(panels) + extra
    fig, ax = plt.subplots(2, ncol, figsize=(3.3 * ncol, 5.6), squeeze=False)
    for n, p in enumerate(panels):
        title, xlabel = _label(p, r)
        top, low = ax[0, n], ax[1, n]
        for c, g in r.groups.items():
            k = r.phase(p.x)
            x, y = r.x(c, p.x)[k], p.sign * g["sigma"][k, p.i, p.j]
            top.plot(x, y, color=COLORS[c], lw=1.2, label=c)
            scale = np.abs(y).max() or 1.0
            low.plot(x, y / scale, color=COLORS[c], lw=1.0)
        top.set_title(title, fontsize=8)
        low.set_xlabel(xlabel)
        low.set_ylabel("each curve / its largest |value|", fontsize=7)
    n = len(panels)
    for c, g in r.groups.items():
        steps = np.arange(len(g["F"]))
        ax[0, n].plot(steps, g["coordination"], color=COLORS[c], lw=1.0)
        ax[1, n].plot(steps, g["relax_steps"], color=COLORS[c], lw=1.0)
        if "unbalanced_force" in g:  # recorded since the equilibrium criterion came
            ax[0, n + 1].semilogy(steps[1:], g["unbalanced_force"][1:], color=COLORS[c], lw=1.0)
    steps_all = np.concatenate([g["relax_steps"] for g in r.groups.values()])
    if len(steps_all) and steps_all.max() > 20 * max(np.median(steps_all), 1):  # a few steps to max_steps
        ax[1, n].set_yscale("log")  # would flatten the others
    ax[0, n].set_title("coordination number (Fig. 55a)", fontsize=8)
    ax[1, n].set_title("relaxation steps per load step (Figs. 37a, 49a)", fontsize=8)
    ax[1, n].set_xlabel("load step")
    ax[0, n + 1].set_title("unbalanced-force ratio at the step's end", fontsize=8)
    _kinetic_energy_in_time(ax[1, n + 1], r)
    if "S" in r.groups:
        rho = r.volume_density("S")
        ax[0, n + 2].plot(np.arange(len(rho)), rho, color=COLORS["S"], lw=1.2)
        ax[0, n + 2].set_title("S: volume density (Fig. 55b)", fontsize=8)
        ax[0, n + 2].axvline(r.n_compression, color="0.6", lw=0.8, ls=":")
        ax[1, n + 2].axis("off")
    return finish(fig, example, r.groups, png)


def _kinetic_energy_in_time(ax, r, steps=8):
    """E_kin against simulation time over the load steps at the turn from compression to shear, as Fig. 49b
    (P, or the first constraint run)."""
    c = "P" if "P" in r.groups else r.constraints[0]
    dt, t0 = float(r.scene["scene"]["timestep"]), 0.0
    for k in range(r.n_compression, min(r.n_compression + steps, len(r.groups[c]["F"]))):
        h = r.relaxation(c, k)
        if len(h):
            ax.semilogy(t0 + h[:, 0] * dt, np.maximum(h[:, 1], 1e-300), color=COLORS[c], lw=0.8)
            t0 += h[-1, 0] * dt
    ax.set_title(f"{c}: E_kin in load steps {r.n_compression}-{r.n_compression + steps - 1} (Figs. 37b, 49b)",
                 fontsize=8)
    ax.set_xlabel("relaxation time from the end of compression")


def _table(rows):
    out = ["| quantity | thesis | rvelab | holds | note |", "|---|---|---|---|---|"]
    def cell(text):  # a | inside a cell (|sigma_11|) would end it
        return str(text).replace("|", "\\|")

    for row in rows:
        holds = {True: "yes", False: "**no**", None: ""}[row.holds]
        out.append(f"| {cell(row.quantity)} | {cell(row.thesis)} | {cell(row.rvelab)} | {holds} | {cell(row.note)} |")
    return out


def _wall(results):
    """Wall time per constraint, mean over the seeds, in minutes."""
    cs = results[0].constraints
    return ", ".join(f"{c} {np.mean([r.groups[c]['wall_time'].sum() for r in results]) / 60:.1f} min" for c in cs)


def load(example, results_dir, quick=False):
    """The complete runs of ``example`` (the tables and figures use those; the status names the others).
    An FE² run is one macro problem, so one stopped short (at an RVE that came apart, or still to be
    resumed) is shown too: its status and rows say how far it got, and a complete run replaces it."""
    read = FE2Result if example.kind == "fe2" else Result
    return [r for r in (read(f) for f in result_files(example, results_dir, quick))
            if r.complete or r.partial]


def tables(results_dir, quick=False, examples=None, store=None):
    """{example name: rows} and the comparison rows, from the result files there are (of ``examples``,
    default all of :data:`rvelab.thesis.examples.EXAMPLES`); with a ``store``
    (:class:`rvelab.thesis.stored.Store`) the relations between examples fall back on its digests and
    stored rows. Also returns the complete runs found per example and the comparisons computed now."""
    examples = EXAMPLES if examples is None else examples
    found = {e.name: load(e, results_dir, quick) for e in examples}
    out = {e.name: rows_of(e, found[e.name]) for e in examples if found[e.name]}
    for e in examples:
        eq = equilibrium_file(e, results_dir, quick)
        if eq and found[e.name]:
            out[e.name] += criteria(found[e.name][0], Result(eq))
    computed, by_key = _between(found, store, quick)
    return out, [row for rows in by_key.values() for row in rows], found, computed


def _between(found, store, quick=False):
    """({key: rows} computed now, {key: rows} to report: computed, else stored) of the relations between
    examples; the inputs are the complete runs found, else the store's digests."""
    digests = {}

    def runs(name):
        if found.get(name):
            return found[name]
        if store is None or name not in BY_NAME:
            return None
        if name not in digests:
            digests[name] = load(BY_NAME[name], store.dir, quick)
        return digests[name]

    stored = store.between() if store is not None else {}
    computed, report = {}, {}
    for first, second, relation in GROUPS:
        key = between_key(relation, first, second)
        a, b = ({n: runs(n) for n in names} for names in (first, second))
        if all(a.values()) and all(b.values()):
            computed[key] = report[key] = compare_groups(relation, a, b)
        elif key in stored:
            report[key] = stored[key]
    for larger, smaller, relation in COMPARISONS:
        key = between_key(relation, larger, smaller)
        a, b = runs(larger), runs(smaller)
        if a and b and all(r.constraints == a[0].constraints for r in a + b):  # runs not yet complete wait
            computed[key] = report[key] = compare(relation, a, b)
        elif key in stored:
            report[key] = stored[key]
    return computed, report


def _has_dump(result):
    return any(result.path.with_suffix(".work").glob("*.lammpstrj"))


def _relative(path, doc):
    """``path`` as the Markdown file ``doc`` links it."""
    try:
        return Path(path).resolve().relative_to(Path(doc).parent.resolve())
    except ValueError:
        return Path(path).resolve()


def write_report(results_dir, doc, figures, quick=False, intro="", store=None):
    """Write ``doc`` (Markdown) and one figure per example with results into ``figures``.

    With a ``store`` (:class:`rvelab.thesis.stored.Store`), an example rendered from its result files
    leaves its section and digests there, and one without result files is reported from them."""
    doc, figures = Path(doc), Path(figures)
    rows, compared, found, computed = tables(results_dir, quick, store=store)
    lines = [intro.rstrip(), ""] if intro else []
    for e in (e for e in EXAMPLES if e.quick or not quick):
        results, name = found[e.name], e.name + ("-quick" if quick else "")
        if results:
            section = _section(e, results, rows[e.name], results_dir, doc, figures, quick)
            if store is not None:
                store.save_section(name, section)
                for r in results:
                    store.write_digest(r)
            lines += section
        elif store is not None and store.section(name):
            kept = store.section(name)
            lines += kept[:2] + [f"*Kept from the report of its run (`{store.dir}/{name}.md`): its result files "
                                 f"are not on the machine that wrote this report.*", ""] + kept[2:] + [""]
        else:
            lines += [f"## {e.section} `{e.name}`: {e.title} ({e.figures})", "",
                      f"No complete run yet (`rvelab thesis run {e.name}`); status: "
                      f"{status(e, results_dir, quick)}.", ""]
    if store is not None and computed:
        store.save_between({**store.between(), **computed})
    if compared:
        lines += ["## Between examples", ""] + _table(compared) + [""]
    doc.parent.mkdir(parents=True, exist_ok=True)
    doc.write_text("\n".join(lines))
    return doc, rows, compared


def _section(e, results, rows, results_dir, doc, figures, quick):
    """The Markdown lines of example ``e``'s section from its complete ``results``; draws its figures."""
    suffix = "-quick" if quick else ""
    seeds = [r.scene["scene"]["seed"] for r in results]
    lines = [f"## {e.section} `{e.name}`: {e.title} ({e.figures})", "",
             f"Scene `rvelab/scenes/thesis/{e.name}{suffix}.toml`; seeds {seeds}; "
             f"wall time per constraint {_wall(results)}; status: {status(e, results_dir, quick)}.", ""]
    lines += _table(rows) + [""]
    png = figure(e, results, figures / f"thesis-{e.name}{suffix}.png")
    lines += [f"![{e.name}]({_relative(png, doc)})", ""]
    if e.states and _has_dump(results[0]):  # MD: site energies, centrosymmetry, fluctuations
        from rvelab.thesis.structure_figures import structure_figure

        c = "S" if "S" in results[0].groups else results[0].constraints[0]
        png = structure_figure(e, results[0], c, figures / f"thesis-{e.name}{suffix}-structure.png")
        lines += [f"![{e.name} structure]({_relative(png, doc)})", ""]
    if results[0].dimension == 2 and results[0].kind == "granular":  # Fig. 38: roses at its states
        from rvelab.plot_grains import plot_roses

        roses = plot_roses(results[0].path, figures / f"thesis-{e.name}{suffix}-roses.png")
        if roses:
            lines += [f"![{e.name} roses]({_relative(roses, doc)})", ""]
    return lines


def failed_checks(rows, compared, checks):
    """(example, row) of the rows made by the relations in ``checks`` that do not hold."""
    bad = [(name, row) for name, table in rows.items() for row in table]
    bad += [("between examples", row) for row in compared]
    return [(name, row) for name, row in bad if row.holds is False and row.relation in checks]
