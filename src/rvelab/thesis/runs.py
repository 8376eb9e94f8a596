"""Running the thesis's examples: result file names, seed variants, status, resume.

Results go to one directory (default ``results/thesis``): ``<example>.h5`` for
the scene's own seed, ``<example>-seed<N>.h5`` for another (its scene, the
example's with ``seed = N``, written beside it as ``<example>-seed<N>.toml``),
``-quick`` before the suffix for the quick variants. A run whose file exists is
resumed from its last completed load step.
"""

import re
from pathlib import Path

DEFAULT_RESULTS = Path("results") / "thesis"


def stem(example, quick=False, seed=None):
    return example.name + ("-quick" if quick else "") + (f"-seed{seed}" if seed is not None else "")


def scene_path(example, results, quick=False, seed=None):
    """The scene file of a run: the packaged one, or its seed variant written into ``results``."""
    src = Path(str(example.scene_file(quick)))
    if seed is None:
        return src
    text = src.read_text()
    text, n_seed = re.subn(r"(?m)^seed = \d+.*$", f"seed = {int(seed)}", text, count=1)
    text, n_name = re.subn(r'(?m)^name = "([^"]+)"', rf'name = "\1-seed{int(seed)}"', text, count=1)
    if not (n_seed and n_name):
        raise ValueError(f"{src}: no 'seed = N' or 'name = ...' line in [scene] to vary")
    out = Path(results) / f"{stem(example, quick, seed)}.toml"
    out.parent.mkdir(parents=True, exist_ok=True)
    if not out.exists() or out.read_text() != text:
        out.write_text(text)
    return out


def result_files(example, results, quick=False):
    """Every result file of ``example`` in ``results`` (its own seed first, then the seed variants)."""
    results = Path(results)
    own = results / f"{stem(example, quick)}.h5"
    others = sorted(results.glob(f"{stem(example, quick)}-seed*.h5"))
    return ([own] if own.exists() else []) + others


def expected_steps(example, quick=False):
    """Load steps per constraint of a full run (F = 1 included) and the constraints it runs."""
    from rvelab.loadpath import count_steps
    from rvelab.scene import load_scene

    scene = load_scene(Path(str(example.scene_file(quick))))
    if scene.kind != "granular":
        return None, []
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
        if n is None:
            out.append(f"{f.name}: exists")
            continue
        with h5py.File(f, "r") as h5:  # the constraints run one after the other
            done = sum(min(len(h5[c]["F"]), n) if c in h5 else 0 for c in runs)
        total = n * len(runs)
        out.append(f"{f.stem}: {'done' if done >= total else f'{done}/{total} load steps'}")
    return ", ".join(out)


def run(example, results, quick=False, seed=None, progress=print):
    """Run (or resume) one example into ``results``; returns the result file."""
    from rvelab.runners import runner
    from rvelab.scene import load_scene

    scene = load_scene(scene_path(example, results, quick, seed))
    out = Path(results) / f"{stem(example, quick, seed)}.h5"
    out.parent.mkdir(parents=True, exist_ok=True)
    runner(scene.kind)(scene, out, resume=out.exists(), progress=progress)
    return out
