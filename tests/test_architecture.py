"""The package's shape: every module imports on its own, no import circles, no private names across modules."""

import ast
import subprocess
import sys
from pathlib import Path

import rvelab

PACKAGE = Path(rvelab.__file__).parent


def modules():
    """name -> path of every module of the installed package."""
    out = {}
    for p in sorted(PACKAGE.rglob("*.py")):
        parts = ("rvelab",) + p.relative_to(PACKAGE).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = p
    return out


def import_graph():
    """Static imports (module and function level) between rvelab modules, and private names imported."""
    mods = modules()
    graph, private = {m: set() for m in mods}, []

    def owner(name):
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name

    for m, p in mods.items():
        package = m if p.name == "__init__.py" else m.rpartition(".")[0]
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.Import):
                targets = [(owner(a.name), None) for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                targets = [(owner(f"{base}.{a.name}") or owner(base), a.name) for a in node.names]
            else:
                continue
            for target, name in targets:
                if target and target != m:
                    graph[m].add(target)
                    if name and name.startswith("_") and not name.startswith("__"):
                        private.append(f"{m} imports {name} from {target}")
    return graph, private


def cycles(graph):
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = []
            while True:
                w = stack.pop()
                on.discard(w)
                part.append(w)
                if w == v:
                    break
            if len(part) > 1:
                found.append(sorted(part))

    for v in graph:
        if v not in index:
            visit(v)
    return found


def test_every_module_imports_in_a_fresh_interpreter():
    names = sorted(n for n in modules() if not n.endswith("__main__"))  # __main__ runs the CLI
    code = "import importlib, sys\nfor n in sys.argv[1:]:\n    importlib.import_module(n)\nprint('ok')"
    run = subprocess.run([sys.executable, "-c", code, *names], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0 and run.stdout.strip() == "ok", run.stderr[-3000:]


def test_no_import_circles_and_no_private_names_across_modules():
    graph, private = import_graph()
    assert len(graph) > 40  # the walk found the package
    assert ("rvelab.lammps_rve" in graph["rvelab.driver"] or "rvelab.scene_rve" in graph["rvelab.driver"])
    assert cycles(graph) == []
    assert private == []


def test_the_cycle_finder_finds_a_circle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_the_api_reference_is_current():
    """doc/api.md is what tools/api_doc.py writes from today's docstrings."""
    tool = Path(__file__).resolve().parents[1] / "tools" / "api_doc.py"
    run = subprocess.run([sys.executable, str(tool), "--check"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]


def reachable(graph, start):
    """Every module ``start`` imports, directly or through others."""
    seen, todo = set(), [start]
    while todo:
        for w in graph[todo.pop()]:
            if w not in seen:
                seen.add(w)
                todo.append(w)
    return seen


def test_fe2_layers_point_one_way():
    """The FE² loop never draws, and what it is made of never sees the run: the strategies get the
    macro state and the farm (no ``self.run``), the record and the export need no solver."""
    graph, _ = import_graph()
    for m in ("rvelab.fe2.solver", "rvelab.fe2.macro_update", "rvelab.fe2.step_record", "rvelab.fe2.farm"):
        assert "rvelab.fe2.plot" not in reachable(graph, m), m
    for m in ("rvelab.fe2.macro_update", "rvelab.fe2.macro_state", "rvelab.fe2.step_record", "rvelab.fe2.export",
              "rvelab.fe2.path_floor", "rvelab.fe2.floor"):
        assert "rvelab.fe2.solver" not in reachable(graph, m), m
    tree = ast.parse((PACKAGE / "fe2" / "macro_update.py").read_text())
    run_refs = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Attribute) and n.attr == "run"
                and isinstance(n.value, ast.Name) and n.value.id == "self"]
    assert run_refs == [], f"macro_update.py reaches into the run at lines {run_refs}"


def test_the_run_lifecycle_takes_its_scene_from_the_caller_and_the_rve_only_the_signal_state():
    """lifecycle and resume_check work on the validated scene they are given (no import of rvelab.scene);
    LammpsRVE polls the ground-floor signal state (rvelab.signals), not the run's lifecycle."""
    graph, _ = import_graph()
    assert "rvelab.scene" not in graph["rvelab.lifecycle"] and "rvelab.scene" not in graph["rvelab.resume_check"]
    assert "rvelab.lifecycle" not in reachable(graph, "rvelab.lammps_rve")
    assert graph["rvelab.signals"] == set()  # the ground floor imports nothing of rvelab
