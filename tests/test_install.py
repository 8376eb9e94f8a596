"""The core install: ``pip install`` of a copy of the checkout, no extras, in a fresh venv.

It must write nothing into the checkout (so a read-only one installs), run the
quick default scene with its plot, and every feature of a missing extra must
say in one line which extra installs it (exit code 2, no traceback). One venv
for all checks; the build fetches scikit-build-core and the LAMMPS wheel from
PyPI (pip's cache makes that fast after the first time).
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import pytest

ROOT = Path(__file__).resolve().parents[1]


def message(feature, extra):
    """The one line of rvelab.extras.MissingExtra."""
    return f"{feature} needs the '{extra}' extra: pip install 'rvelab[{extra}]'"


def checkout_files(root):
    """Tracked and untracked, not ignored files of the git checkout at ``root`` (relative paths)."""
    try:
        out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=root,
                             capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: nothing to copy")
    return [f for f in out.decode().split("\0") if f and (root / f).is_file()]  # a deleted tracked file is left out


def snapshot(tree):
    """Every path under ``tree`` with its size and mtime (None for directories)."""
    return {str(p.relative_to(tree)): None if p.is_dir() else (p.stat().st_size, p.stat().st_mtime_ns)
            for p in tree.rglob("*")}


def clean_environment(venv):
    """This process's environment without the test venv and what importing rvelab and lammps set in it."""
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("LAMMPS_", "PYTHON", "VIRTUAL_ENV", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"))}
    own = str(Path(sys.prefix) / "bin")
    env["PATH"] = os.pathsep.join([str(venv / "bin")] + [p for p in env.get("PATH", "").split(os.pathsep) if p != own])
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    return env


@pytest.fixture(scope="module")
def core(tmp_path_factory):
    """A fresh venv with the core package installed from a copy of the checkout."""
    tmp = tmp_path_factory.mktemp("install")
    src, venv = tmp / "checkout", tmp / "venv"
    for f in checkout_files(ROOT):
        (src / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, src / f)
    before = snapshot(src)
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    env = clean_environment(venv)
    # a plain install (build isolation fetches the build requirements); --no-compile only skips the .pyc files
    pip = subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "--quiet", "--no-compile", str(src)],
                         env=env, cwd=tmp, capture_output=True, text=True)
    assert pip.returncode == 0, f"pip install of the checkout failed:\n{pip.stdout[-3000:]}\n{pip.stderr[-3000:]}"

    def run(*args):
        return subprocess.run([str(a) for a in args], env=env, cwd=tmp, capture_output=True, text=True)

    yield {"tmp": tmp, "src": src, "bin": venv / "bin", "run": run, "before": before, "after": snapshot(src)}
    shutil.rmtree(venv, ignore_errors=True)  # about 0.7 GB


def assert_one_line(proc, line):
    """The command failed with exit code 2 and ``rvelab: line`` as all its stderr."""
    assert "Traceback" not in proc.stderr, proc.stderr
    assert (proc.returncode, proc.stderr.strip().splitlines()) == (2, [f"rvelab: {line}"]), proc.stderr


def test_install_writes_nothing_into_the_checkout(core):
    new = sorted(set(core["after"]) - set(core["before"]))
    changed = sorted(p for p in core["before"] if core["after"].get(p) != core["before"][p])
    assert (new, changed) == ([], [])


def test_core_install_has_no_extras(core):
    probe = core["run"](core["bin"] / "python", "-c", "import importlib.util as u; "
                        "print([m for m in ('ase', 'skfem', 'mpi4py') if u.find_spec(m)])")
    assert probe.stdout.strip() == "[]", probe.stderr


def test_quick_default_scene_with_its_plot(core):
    out = core["tmp"] / "demo" / "q.h5"
    proc = core["run"](core["bin"] / "rvelab", "demo", "--quick", "--out", out)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    assert h5py.is_hdf5(out)
    png = out.with_suffix(".png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_validate_names_the_ase_extra(core):
    proc = core["run"](core["bin"] / "rvelab", "validate", "--quick", "--out", core["tmp"] / "validation")
    assert_one_line(proc, message("validation against ASE", "ase"))


def test_fe2_scene_names_the_fe2_extra_before_computing(core):
    out_dir = core["tmp"] / "fe2"
    proc = core["run"](core["bin"] / "rvelab", "run", core["src"] / "inputs/scenes/fe2-patch.toml",
                       "--out", out_dir / "patch.h5")
    assert_one_line(proc, message("FE² (scikit-fem)", "fe2"))
    assert "[fe2]" not in proc.stdout  # no RVE jammed, no load step
    assert [p for p in out_dir.rglob("*") if p.is_file()] == []  # nothing written


def test_to_ase_names_the_ase_extra(core):
    code = """
import rvelab
from rvelab.build import fcc_cube, to_ase
from rvelab.extras import MissingExtra
try:
    to_ase(fcc_cube(2, 3.61))
except MissingExtra as exc:
    assert isinstance(exc, rvelab.SetupError) and exc.__cause__ is None and exc.__suppress_context__
    print(exc)
"""
    proc = core["run"](core["bin"] / "python", "-c", code)
    assert (proc.returncode, proc.stdout.strip()) == (0, message("converting an RVE to ase.Atoms", "ase")), proc.stderr
