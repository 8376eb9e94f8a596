"""Running the thesis's examples: result file names, seed variants, status, resume.

Results go to one directory (default ``results/thesis``): ``<example>.h5`` for
the scene's own seed, ``<example>-seed<N>.h5`` for another (its scene, the
example's with ``seed = N``, written beside it as ``<example>-seed<N>.toml``),
``<example>-equilibrium.h5`` under the equilibrium criterion instead of the
thesis's (:func:`variant_text`), ``-quick`` after the name for the quick variants. A run whose file exists is
resumed from its last completed load step.
"""

from pathlib import Path

from rvelab.errors import SetupError

DEFAULT_RESULTS = Path("results") / "thesis"
#: [scene] max_hours of an equilibrium variant (rvelab check's bound on it is loose, see variant_text)
EQUILIBRIUM_MAX_HOURS = 1000.0


def stem(example, quick=False, seed=None, equilibrium=False):
    return (example.name + ("-quick" if quick else "") + (f"-seed{seed}" if seed is not None else "")
            + ("-equilibrium" if equilibrium else ""))


def variant_text(text, where, seed=None, equilibrium=False):
    """A scene's text with another seed and/or the equilibrium criterion (Cundall's damping until the
    unbalanced-force ratio is at most ``unbalanced_tol``), its name marked; every other line kept."""
    import tomllib

    from rvelab.scene_text import set_keys

    scene = tomllib.loads(text)
    suffix = (f"-seed{int(seed)}" if seed is not None else "") + ("-equilibrium" if equilibrium else "")
    values = {"scene.name": scene["scene"]["name"] + suffix}
    if seed is not None:
        values["scene.seed"] = int(seed)
    if equilibrium:
        if scene.get("contact", {}).get("model") == "ellipse":
            raise SetupError(f"{where}: the equilibrium variant relaxes with Cundall's damping, which does not "
                             f"turn elliptical grains (fix nve/sphere); it is for the sphere examples")
        if scene.get("relax", {}).get("method") != "thesis":
            raise SetupError(f"{where}: the equilibrium variant replaces [relax] method = \"thesis\", which "
                             f"this scene does not have")
        # rvelab check bounds Cundall's relaxation by max_steps per load step: 70 h for spheres-513 (its full
        # equilibrium run took 21 min on one core, the other running another job), 22 days for spheres-4076;
        # a limit that lets both run
        values.update({"relax.method": "cundall", "relax.criterion": "unbalanced",
                       "scene.max_hours": max(float(scene["scene"].get("max_hours", 0)), EQUILIBRIUM_MAX_HOURS)})
    return set_keys(text, values, where)


def scene_path(example, results, quick=False, seed=None, equilibrium=False):
    """The scene file of a run: the packaged one, or its variant written into ``results``."""
    src = Path(str(example.scene_file(quick)))
    if seed is None and not equilibrium:
        return src
    text = variant_text(src.read_text(), str(src), seed, equilibrium)
    out = Path(results) / f"{stem(example, quick, seed, equilibrium)}.toml"
    out.parent.mkdir(parents=True, exist_ok=True)
    if not out.exists() or out.read_text() != text:
        out.write_text(text)
    return out


def result_files(example, results, quick=False):
    """Every result file of ``example`` under the thesis's criterion in ``results`` (its own seed first, then
    the seed variants); :func:`equilibrium_file` is the one under the equilibrium criterion."""
    results = Path(results)
    own = results / f"{stem(example, quick)}.h5"
    others = sorted(f for f in results.glob(f"{stem(example, quick)}-seed*.h5") if "-equilibrium" not in f.name)
    return ([own] if own.exists() else []) + others


def equilibrium_file(example, results, quick=False):
    """The result file of the equilibrium variant (the scene's own seed), or None."""
    f = Path(results) / f"{stem(example, quick, equilibrium=True)}.h5"
    return f if f.exists() else None


def expected_steps(example, quick=False):
    """Load steps per constraint of a full run (F = 1 included) and the constraints it runs."""
    from rvelab.loadpath import count_steps
    from rvelab.scene import load_scene

    scene = load_scene(Path(str(example.scene_file(quick))))
    if scene.kind == "fe2":  # one run of the macro problem
        return scene["macro"]["load_steps"] + 1, ["fe2"]
    return count_steps(scene["load"]) + 1, list(scene["constraints"]["run"])


def status(example, results, quick=False):
    """'not run', or for each result file of ``example`` 'done' or 'k/N load steps' (over its constraints)."""
    import h5py

    files = result_files(example, results, quick)
    n, runs = expected_steps(example, quick)
    if not files:
        return "not run"
    out = []
    for f in files:
        with h5py.File(f, "r") as h5:  # the constraints run one after the other
            done = sum(min(len(h5[c]["F"]), n) if c in h5 else 0 for c in runs)
            stopped = h5.attrs.get("stopped", "")  # an FE² run that cannot go on says why
            refused = [c for c in runs if h5.attrs.get(f"refused_{c}")]  # rvelab.driver: refused at setup
        total = n * len(runs)
        out.append(f"{f.stem}: {'done' if done >= total else f'{done}/{total} load steps'}"
                   + (f" (stopped: {stopped})" if stopped else "")
                   + (f" ({', '.join(refused)} refused at its setup)" if refused else ""))
    return ", ".join(out)


def run(example, results, quick=False, seed=None, progress=print, equilibrium=False):
    """Run (or resume) one example (or its variant) into ``results``; returns the result file."""
    from rvelab.runners import runner
    from rvelab.scene import load_scene

    scene = load_scene(scene_path(example, results, quick, seed, equilibrium))
    out = Path(results) / f"{stem(example, quick, seed, equilibrium)}.h5"
    out.parent.mkdir(parents=True, exist_ok=True)
    runner(scene.kind)(scene, out, resume=out.exists(), progress=progress)
    return out
