"""The plugin loads in the wheel's lmp and in Python, and refuses a LAMMPS of another version."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import rvelab
from rvelab.plugin import build_info, plugin_path

BIN = Path(sys.executable).parent
DECKS = Path(__file__).resolve().parent.parent / "inputs" / "decks"
PLUGINS = Path(__file__).resolve().parent.parent / "plugins"


def clean_env():
    env = dict(os.environ)
    for key in ("LD_LIBRARY_PATH", "LAMMPS_PLUGIN_PATH"):
        env.pop(key, None)
    return env


def run_deck(tmp_path, launcher=()):
    for name in ("linear_demo.lmp", "linear_demo.data", "linear_demo.frame"):
        shutil.copy(DECKS / name, tmp_path / name)
    run = subprocess.run([*launcher, str(BIN / "lmp"), "-in", "linear_demo.lmp", "-log", "none"],
                         cwd=tmp_path, env=clean_env(), capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    line = [ln for ln in run.stdout.splitlines() if ln.startswith("RVELAB sigma11")][0].split()
    return float(line[2]), float(line[4])


def test_lmp_runs_plain_deck_without_plugin_load(tmp_path):
    deck = (DECKS / "linear_demo.lmp").read_text().splitlines()
    assert not [ln for ln in deck if ln.strip().startswith("plugin")]
    sigma11, volume = run_deck(tmp_path)
    # 2% compression of the relaxed free cluster: compressive stress, |v| = det F |V|
    assert sigma11 < 0
    assert volume == pytest.approx(0.98 * 100.46680408627203, rel=1e-12)
    # the same deck on two MPI ranks (mpiexec of the mpich wheel)
    (tmp_path / "mpi").mkdir()
    sigma11_2, volume_2 = run_deck(tmp_path / "mpi", launcher=(str(BIN / "mpiexec"), "-n", "2"))
    assert sigma11_2 == pytest.approx(sigma11, rel=1e-9)
    assert volume_2 == volume


def test_python_instance_has_fix_style():
    lmp = rvelab.lammps_instance()
    try:
        assert lmp.has_style("fix", "rve/linear")
        assert lmp.version() == build_info()["lammps_version_num"]
    finally:
        lmp.close()


def test_info_lists_styles_and_versions():
    run = subprocess.run([str(BIN / "rvelab"), "info"], env=clean_env(), capture_output=True,
                         text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert "rve/linear" in run.stdout
    assert str(plugin_path()) in run.stdout
    assert "mpich" in run.stdout and rvelab.__version__ in run.stdout


def test_plugin_for_another_lammps_version_is_refused(tmp_path):
    """A plugin built for another LAMMPS version prints a refusal and registers nothing."""
    build = tmp_path / "build"
    cfg = subprocess.run(["cmake", "-S", str(PLUGINS), "-B", str(build),
                          f"-DPython_EXECUTABLE={sys.executable}",
                          "-DRVELAB_CLAIM_LAMMPS_VERSION_NUM=20240207"],
                         capture_output=True, text=True, timeout=300)
    assert cfg.returncode == 0, cfg.stdout + cfg.stderr
    make = subprocess.run(["cmake", "--build", str(build), "-j", "2"], capture_output=True,
                          text=True, timeout=600)
    assert make.returncode == 0, make.stdout[-3000:] + make.stderr[-3000:]
    foreign = build / "rveplugin.so"
    # load only the foreign plugin: keep the installed one off the plugin path
    script = f"""
import ctypes, lammps, os
from rvelab.engine import preload_mpi
preload_mpi()
lmp = lammps.lammps(cmdargs=["-nocite", "-log", "none", "-screen", "none"])
lmp.command("plugin clear")  # unload the installed (auto-loaded) plugin
assert not lmp.has_style("fix", "rve/linear")
lmp.command("plugin load {foreign}")
print("registered", lmp.has_style("fix", "rve/linear"))
"""
    env = clean_env()
    run = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                         timeout=120, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert "built for LAMMPS 20240207" in run.stderr
    assert "refuses to load into LAMMPS 20250722" in run.stderr
    assert "registered False" in run.stdout
