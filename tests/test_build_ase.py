"""RVEs through ase.io (extxyz) and back with their frames, and the import graph of the builders."""

import numpy as np
import pytest

from rvelab.build import fcc_cube, from_ase, granular_rve, periodic_packing, to_ase

ase_io = pytest.importorskip("ase.io")

#: extxyz writes per-atom floats as %16.8f: positions, radii, area vectors and masses come back
#: rounded to 8 decimals (half a unit of the last one, plus the parse); every other field is exact
ROUND = 0.5e-8 * (1 + 1e-6)


@pytest.fixture(scope="module")
def rves():
    p2 = periodic_packing(40, (1.0, 2.0), 0.8, dimension=2, seed=3, compress_steps=2000)
    p3 = periodic_packing(40, (1.0, 1.5), 0.5, dimension=3, seed=3, compress_steps=2000)
    circle = granular_rve(p2, shape="circle")  # no links, no cell
    circle.info["note"] = 'quotes " \' a backslash \\ 100 % and ü'  # what ASE's JSON escapes lose
    return {"granular-2d": granular_rve(p2), "granular-3d": granular_rve(p3),
            "fcc": fcc_cube(3, 3.61, mass=63.546), "granular-2d-circle": circle}


def assert_same_rve(back, rve, atol):
    """Every field of two RVEs equal; the per-atom floats to ``atol`` (absolute)."""
    close = dict(rtol=0, atol=atol)
    assert (back.dimension, back.natoms) == (rve.dimension, rve.natoms)
    np.testing.assert_allclose(back.positions, rve.positions, **close)
    if rve.radii is None:
        assert back.radii is None
    else:
        np.testing.assert_allclose(back.radii, rve.radii, **close)
    assert back.mass == pytest.approx(rve.mass, rel=0, abs=atol)
    assert back.density == rve.density
    if rve.cell is None:
        assert back.cell is None
    else:
        np.testing.assert_array_equal(back.cell, rve.cell)
    a, b = back.frame, rve.frame
    assert a.dimension == b.dimension
    assert [(r.volume, tuple(r.origin), tuple(r.tag_range)) for r in a.rves] == \
           [(r.volume, tuple(r.origin), tuple(r.tag_range)) for r in b.rves]
    for name in ("tags", "rve", "links", "facets", "facet_rve"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
        assert getattr(a, name).shape == getattr(b, name).shape, name
    np.testing.assert_allclose(a.area, b.area, **close)
    assert back.info == rve.info


@pytest.mark.parametrize("kind", ["granular-2d", "granular-3d", "fcc", "granular-2d-circle"])
def test_rve_round_trips_through_extxyz(kind, rves, tmp_path):
    rve = rves[kind]
    assert_same_rve(from_ase(to_ase(rve)), rve, atol=0.0)  # in memory: exact
    path = tmp_path / "rve.xyz"
    ase_io.write(path, to_ase(rve), format="extxyz")
    back = from_ase(ase_io.read(path))
    assert_same_rve(back, rve, atol=ROUND)
    assert back.summary() == rve.summary()


def test_from_ase_reads_the_earlier_form(rves):
    """Before the extxyz encoding, links, facets and origin were lists and the summary a dict."""
    import json
    from urllib.parse import unquote

    rve = rves["granular-3d"]
    atoms = to_ase(rve)
    atoms.info["rvelab_links"] = rve.frame.links.tolist()
    atoms.info["rvelab_facets"] = rve.frame.facets.tolist()
    atoms.info["rvelab_origin"] = list(rve.frame.rves[0].origin)
    atoms.info["rvelab_summary"] = json.loads(unquote(atoms.info["rvelab_summary"]))
    assert_same_rve(from_ase(atoms), rve, atol=0.0)


def test_no_import_circle_among_the_builders():
    """The module- and function-level imports among rvelab.builders.* form no cycle."""
    import ast
    from pathlib import Path

    import rvelab.builders

    root = Path(rvelab.builders.__file__).parent
    paths = {p.stem: p for p in root.glob("*.py") if p.stem != "__init__"}
    graph = {name: {node.module.split(".")[2] for node in ast.walk(ast.parse(path.read_text()))
                    if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("rvelab.builders.")}
             for name, path in paths.items()}
    path, done = [], set()

    def visit(m):
        assert m not in path, f"import circle: {' -> '.join(path[path.index(m):] + [m])}"
        if m not in done:
            path.append(m)
            for d in graph[m]:
                visit(d)
            path.pop()
            done.add(m)

    for m in graph:
        visit(m)
