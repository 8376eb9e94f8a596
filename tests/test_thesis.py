"""``rvelab thesis``: every example's quick variant runs and shows the relations its size can show."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

from rvelab.errors import SetupError
from rvelab.scene import load_scene
from rvelab.thesis.examples import BY_NAME, EXAMPLES
from rvelab.thesis.runs import EQUILIBRIUM_MAX_HOURS, scene_path

RVELAB = [sys.executable, "-m", "rvelab"]


@pytest.fixture(scope="module")
def quick_results(tmp_path_factory):
    out = tmp_path_factory.mktemp("thesis")
    run = subprocess.run(RVELAB + ["thesis", "run", "all", "--quick", "--quiet", "--results", str(out)],
                         capture_output=True, text=True, timeout=1200)
    return out, run


def test_all_quick_variants_run_and_keep_the_thesis_relations(quick_results):
    """Bound order D >= P >= S at the end of compression and at the largest shear, every granular load
    step at rest (E_kin / E_kin,max <= tol), the sawtooth's negative residual shear stress; the MD metals
    of 10.1.1 ordered as the thesis says (Al, Pb softer than Ag, Au, Cu in sigma_13); every FE² load step
    of chapter 6 in equilibrium."""
    out, run = quick_results
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    quick = [e for e in EXAMPLES if e.quick]
    assert sorted(p.name for p in out.glob("*.h5")) == sorted(f"{e.name}-quick.h5" for e in quick)
    for e in quick:
        if e.kind == "fe2":  # FE²: every load step ends in equilibrium, recomputed from the stored stresses
            assert re.search(rf"^ok   {re.escape(e.name)}: largest \|r\| / \|f_int\|", run.stdout, re.M), e.name
        elif not e.section.startswith("10."):  # MD samples at temperature: no E_kin criterion
            assert re.search(rf"^ok   {re.escape(e.name)}: E_kin / E_kin,max", run.stdout, re.M), e.name
        if e.relations and "bound_order" in e.relations:
            assert len(re.findall(rf"^ok   {re.escape(e.name)}: bound order", run.stdout, re.M)) == 3, e.name
    assert len(re.findall(r"^ok   ellipses-256-sawtooth: [DPS]: sigma_12 back at F_12 = 0: -", run.stdout, re.M)) == 3
    assert len(re.findall(r"^ok   between examples: [DPS]: (sigma_13 at the end|d sigma_13 / dF).*Al [\d.e+]+, "
                          r"Pb [\d.e+]+, Ag", run.stdout, re.M)) == 6


def test_list_shows_every_example_and_its_status(quick_results):
    out, _ = quick_results
    run = subprocess.run(RVELAB + ["thesis", "list", "--results", str(out)], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    for e in EXAMPLES:
        assert re.search(rf"^{re.escape(e.name)} +{re.escape(e.section)} ", run.stdout, re.M), e.name
    run = subprocess.run(RVELAB + ["thesis", "list", "--quick", "--results", str(out)], capture_output=True,
                         text=True, timeout=120)
    for e in EXAMPLES:  # every load step of every constraint is in its file
        if e.quick:
            assert re.search(rf"^{re.escape(e.name)} .* {re.escape(e.name)}-quick: done$", run.stdout, re.M), e.name


def test_report_writes_one_table_and_figure_per_example(quick_results, tmp_path):
    out, _ = quick_results
    doc, figures = tmp_path / "thesis.md", tmp_path / "figures"
    run = subprocess.run(RVELAB + ["thesis", "report", "--quick", "--results", str(out), "--doc", str(doc),
                                   "--figures", str(figures)], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    text = doc.read_text()
    for e in EXAMPLES:
        if e.quick:
            assert f"`{e.name}`" in text and (figures / f"thesis-{e.name}-quick.png").stat().st_size > 10_000
    assert text.count("| quantity | thesis | rvelab | holds | note |") == sum(e.quick for e in EXAMPLES) + 1


def test_a_report_without_result_files_keeps_every_section_and_relation_from_its_store(quick_results, tmp_path):
    """The result files are not committed: the report kept in a store (sections, digests, the relations
    between examples) rebuilds the same document on a machine without them, and a digest holds the
    same load-step arrays as its result file at a fraction of its size."""
    import numpy as np

    from rvelab.thesis.relations import Result
    from rvelab.thesis.report import write_report
    from rvelab.thesis.stored import Store

    out, _ = quick_results
    store = Store(tmp_path / "store")
    first, rows, compared = write_report(out, tmp_path / "a.md", tmp_path / "figures", quick=True, store=store)
    empty = tmp_path / "empty"
    empty.mkdir()
    (store.dir / "between.json").unlink()  # the relations between examples must come from the digests
    second, rows2, compared2 = write_report(empty, tmp_path / "b.md", tmp_path / "figures2", quick=True,
                                            store=Store(tmp_path / "store"))
    assert rows2 == {} and not list((tmp_path / "figures2").glob("*.png"))  # nothing rendered anew
    kept = [ln for ln in second.read_text().splitlines() if not ln.startswith("*Kept from the report")]
    assert [ln for ln in kept if ln] == [ln for ln in first.read_text().splitlines() if ln]
    metals = [r for r in compared2 if r.relation == "softer_in_shear"]
    assert len(metals) == 6 and metals == [r for r in compared if r.relation == "softer_in_shear"]
    for raw in out.glob("sc-4631-*-quick.h5"):  # the metals' relation came from their digests
        digest = Result(store.dir / raw.name)
        assert digest.digest and not Result(raw).digest
        assert raw.stat().st_size > 3 * digest.path.stat().st_size
        for c, g in Result(raw).groups.items():
            assert all(np.array_equal(g[k], digest.groups[c][k]) for k in g), (raw.name, c)


def test_a_seed_variant_is_the_scene_with_another_seed_and_name(tmp_path):
    e = EXAMPLES[-1]
    path = scene_path(e, tmp_path, seed=7)
    own = Path(str(e.scene_file())).read_text().splitlines()
    variant = path.read_text().splitlines()
    changed = [(a, b) for a, b in zip(own, variant) if a != b]
    assert len(own) == len(variant) and len(changed) == 2
    assert changed[0][1] == f'name = "{e.name}-seed7"' and changed[1][1] == "seed = 7"


def test_the_equilibrium_variant_relaxes_with_cundall_to_the_unbalanced_criterion(tmp_path):
    e = BY_NAME["spheres-513"]
    own = Path(str(e.scene_file(quick=True))).read_text()
    variant = load_scene(scene_path(e, tmp_path, quick=True, equilibrium=True))
    assert variant.name == "spheres-513-quick-equilibrium"
    assert variant["relax"]["method"] == "cundall" and variant["relax"]["criterion"] == "unbalanced"
    original = load_scene(Path(str(e.scene_file(quick=True))))
    for section in ("build", "contact", "constraints", "load"):  # the same RVE, law and path
        assert variant[section] == original[section], section
    # criterion and max_hours added (rvelab check bounds Cundall's relaxation by max_steps per step)
    assert len(variant.text.splitlines()) == len(own.splitlines()) + 2
    assert variant["scene"]["max_hours"] == EQUILIBRIUM_MAX_HOURS > original["scene"]["max_hours"]
    with pytest.raises(SetupError, match="Cundall's damping, which does not turn elliptical grains"):
        scene_path(BY_NAME["ellipses-256"], tmp_path, equilibrium=True)


@pytest.mark.parametrize("name", ["spheres-513", "spheres-4076"])
def test_the_full_equilibrium_variants_pass_the_run_time_check(tmp_path, name):
    """rvelab check bounds Cundall's relaxation by max_steps per load step (22 days for spheres-4076): the
    variant's max_hours lets both full-size sphere examples start."""
    from rvelab.check import preflight

    plan = preflight(load_scene(scene_path(BY_NAME[name], tmp_path, equilibrium=True)))
    assert plan.seconds / 3600 > 24  # above the default limit: the variant needs its own
    assert plan.hours_limit == EQUILIBRIUM_MAX_HOURS


def test_unknown_example_is_refused_with_the_allowed_names():
    run = subprocess.run(RVELAB + ["thesis", "run", "spheres-9"], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and "unknown example 'spheres-9'; allowed: ellipses-256" in run.stderr
