"""Nothing lost, nothing silent: atomic load steps, one owner per output, resumes that check what they resume.

Runs go through the command line in subprocesses, killed at chosen write
boundaries (``RVELAB_FAULT``, :func:`rvelab.results._fault`) or by signals at
random moments; every killed run must leave a readable file whose datasets
have equal lengths, and ``--resume`` must end where the unbroken run ends.
"""

import os
import random
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

RVELAB = Path(sys.executable).parent / "rvelab"
SCENES = Path(__file__).resolve().parents[1] / "inputs" / "scenes"
SCENE = SCENES / "granular-2d-quick.toml"  # 80 discs, D P S, 5 rows each


def env(**extra):
    e = {k: v for k, v in os.environ.items() if k not in ("LD_LIBRARY_PATH", "RVELAB_FAULT")}
    e.update(extra)
    return e


def start(scene, out, *args, **extra):
    return subprocess.Popen([str(RVELAB), "run", str(scene), "--out", str(out), "--no-plot", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env(**extra))


def run(scene, out, *args, **extra):
    p = start(scene, out, *args, **extra)
    stdout, stderr = p.communicate(timeout=900)
    return p.returncode, stdout, stderr


def consistent(path):
    """The file opens, and every appended group's datasets have one length; returns {group: rows}."""
    rows = {}
    with h5py.File(path, "r") as h5:
        assert "scene" in h5.attrs
        for name, g in h5.items():
            lengths = {ds.shape[0] for ds in g.values()
                       if isinstance(ds, h5py.Dataset) and ds.shape and ds.maxshape[0] is None}
            if lengths:
                assert len(lengths) == 1, (name, lengths)
                rows[name] = lengths.pop()
    return rows


def same_results(a, b, groups):
    """Every per-step dataset of ``groups`` equal bit for bit (the measured wall and CPU times aside)."""
    with h5py.File(a, "r") as ha, h5py.File(b, "r") as hb:
        for c in groups:
            assert set(ha[c]) == set(hb[c]), c
            for name, x in ha[c].items():
                if isinstance(x, h5py.Dataset) and name not in ("wall_time", "rank_cpu_time"):
                    assert np.array_equal(x[()], hb[c][name][()], equal_nan=True), (c, name)


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole") / "whole.h5"
    code, _, err = run(SCENE, out)
    assert code == 0, err
    return out


@pytest.mark.parametrize("point, n", [("mid-append", 4), ("before-close", 7), ("before-rename", 12)])
def test_a_kill_at_a_write_boundary_loses_at_most_that_step(tmp_path, whole, point, n):
    out = tmp_path / "part.h5"
    code, _, err = run(SCENE, out, RVELAB_FAULT=f"{point}:{n}")
    assert code == -signal.SIGKILL, err
    rows = consistent(out)  # readable, equal lengths
    # the step being written is lost, nothing else (the file's creation is the first commit)
    assert sum(rows.values()) == (n - 1 if point == "mid-append" else n - 2)
    code, _, err = run(SCENE, out, "--resume")  # the killed run's lock does not block
    assert code == 0, err
    assert not (out.parent / (out.name + ".lock")).exists()
    same_results(whole, out, "DPS")


MORE_SIGNALS = [pytest.param(s, seed, marks=pytest.mark.slow)
                for seed, s in enumerate([signal.SIGTERM, signal.SIGKILL, signal.SIGINT] * 4, start=10)]


@pytest.mark.parametrize("sig, seed", [(signal.SIGTERM, 1), (signal.SIGKILL, 2), (signal.SIGTERM, 3)] + MORE_SIGNALS)
def test_a_signal_at_a_random_moment_then_resume_gives_the_whole_run(tmp_path, whole, sig, seed):
    out = tmp_path / "part.h5"
    p = start(SCENE, out)
    time.sleep(random.Random(seed).uniform(2.0, 5.0))
    p.send_signal(sig)
    _, err = p.communicate(timeout=600)
    if sig != signal.SIGKILL and p.returncode != 0:
        # 130 with a message; killed by the default handler only while Python still starts up
        assert p.returncode == 130 or (p.returncode == -sig and not out.exists()), err
        assert "Traceback" not in err, err
    if out.exists():
        consistent(out)
        code, _, err = run(SCENE, out, "--resume")
    else:  # killed before the first step was written: nothing to resume, start anew
        code, _, err = run(SCENE, out)
    assert code == 0, err
    same_results(whole, out, "DPS")


def test_a_second_run_on_an_output_in_use_is_refused(tmp_path, whole):
    out = tmp_path / "busy.h5"
    first = start(SCENE, out)
    for line in first.stdout:  # the first run has written a step
        if line.startswith("[D] load step 1/"):
            break
    for args in ((), ("--resume",)):
        code, _, err = run(SCENE, out, *args)
        assert code == 2 and "Traceback" not in err
        assert f"{out} is in use by another run (process {first.pid}" in err
    assert first.wait(timeout=600) == 0
    same_results(whole, out, "DPS")  # the first run's file is unharmed


def test_resume_refuses_a_changed_scene_and_names_the_keys(tmp_path):
    text = SCENE.read_text()
    scene = tmp_path / "s.toml"
    scene.write_text(text.replace("run = [\"D\", \"P\", \"S\"]", "run = [\"P\"]"))
    out = tmp_path / "s.h5"
    code, _, err = run(scene, out)
    assert code == 0, err
    changed = tmp_path / "s2.toml"
    changed.write_text(scene.read_text().replace("particles = 80", "particles = 90")
                       .replace("compression = 0.02", "compression = 0.03"))
    for args in (("--resume",), ("--resume", "--allow-changes")):
        code, _, err = run(changed, out, *args)
        assert code == 2 and "Traceback" not in err, err
        assert "[build] particles: 80 in the file, 90 now" in err
        assert "[load] compression: 0.02 in the file, 0.03 now" in err
    with h5py.File(out) as h5:
        assert h5["P/F"].shape[0] == 5  # untouched


def test_resume_with_allowed_changes_appends_load_steps(tmp_path):
    """More shear steps at the end keep the completed ones: with --allow-changes the run continues."""
    base = SCENE.read_text().replace("run = [\"D\", \"P\", \"S\"]", "run = [\"P\"]")
    short, longer = tmp_path / "a.toml", tmp_path / "b.toml"
    short.write_text(base.replace("shear_steps = 2", "shear_steps = 1").replace("shear = 0.04", "shear = 0.02"))
    longer.write_text(base.replace("shear_steps = 2", "shear_steps = 2").replace("shear = 0.04", "shear = 0.04"))
    out = tmp_path / "grow.h5"
    assert run(short, out)[0] == 0
    code, _, err = run(longer, out, "--resume")
    assert code == 2 and "--allow-changes accepts" in err
    code, _, err = run(longer, out, "--resume", "--allow-changes")
    assert code == 0, err
    whole = tmp_path / "whole.h5"
    assert run(longer, whole)[0] == 0
    same_results(whole, out, "P")
    with h5py.File(out) as h5:
        assert h5.attrs["scene"] == longer.read_text() and "scene_history" in h5.attrs
    # 0.06 in 3 steps is not 0.04 in 2 in the last bit of the completed steps' F: the refusal says so
    odd = tmp_path / "c.toml"
    odd.write_text(base.replace("shear_steps = 2", "shear_steps = 3").replace("shear = 0.04", "shear = 0.06"))
    code, _, err = run(odd, out, "--resume", "--allow-changes")
    assert code == 2 and "Traceback" not in err, err
    assert "[load] shear: 0.04 in the file, 0.06 now" in err
    assert re.search(r"completed load step \d+ would change: its F\d\d is [-\d.e]+ in the file and [-\d.e]+ now", err), err


def test_a_kill_while_an_fe2_step_and_its_checkpoint_are_written(tmp_path):
    """FE²: the step's record and its checkpoint go in together or not at all; the resume ends where the
    whole run ends. Commits: 1 the file, 2 the mesh, 3 load step 0, 4 load step 1, ..."""
    from test_fe2 import square_scene

    scene = square_scene(tmp_path, load_steps=2)
    whole = tmp_path / "whole.h5"
    assert run(scene, whole)[0] == 0
    for fault, rows in (("mid-append:2", 1), ("before-rename:4", 1)):
        out = tmp_path / f"{fault.replace(':', '-')}.h5"
        code, _, err = run(scene, out, RVELAB_FAULT=fault)
        assert code == -signal.SIGKILL, err
        assert consistent(out)["fe2"] == rows
        with h5py.File(out) as h5:
            assert h5["checkpoint"].attrs["step"] == rows - 1  # the checkpoint of the last committed step
        code, _, err = run(scene, out, "--resume")
        assert code == 0, err
        same_results(whole, out, ["fe2"])
        with h5py.File(whole) as a, h5py.File(out) as b:  # the instances' restart files, header and all
            ca, cb = a["checkpoint"], b["checkpoint"]
            assert ca.attrs["instances"] == cb.attrs["instances"]
            for i in range(int(ca.attrs["instances"])):
                assert ca[f"instance-{i}"][()].tobytes() == cb[f"instance-{i}"][()].tobytes(), i


def test_ctrl_c_while_the_rve_is_built_is_a_message(tmp_path):
    """SIGINT a few seconds in (the 300-sphere packing is still being built, or the first steps run)."""
    from rvelab.cli import default_scene

    out = tmp_path / "early.h5"
    p = start(default_scene(), out)
    time.sleep(3.0)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=600)
    assert p.returncode == 130 and "Traceback" not in err, err
    assert "interrupted" in err
    if out.exists():
        consistent(out)
    else:
        assert "nothing was written" in err


def test_an_output_that_cannot_be_written_is_a_message(tmp_path):
    (tmp_path / "file").write_text("not a folder")
    code, _, err = run(SCENE, tmp_path / "file" / "x.h5")
    assert code == 2 and "Traceback" not in err, err
    assert "cannot make the folder" in err and "file" in err


def test_a_quantity_new_to_a_resumed_file_gets_nan_in_the_earlier_rows(tmp_path):
    """A later version records more per step: resuming an older file must not leave that dataset
    shorter than the others (the next open would cut every dataset to it)."""
    from rvelab.results import ResultFile

    out = tmp_path / "old.h5"
    with ResultFile(out, {"kind": "granular"}) as res:
        for k in range(3):
            res.append("D", {"F": np.eye(3) * (1 + k), "sigma": np.full((3, 3), k)})
    with ResultFile(out, resume=True) as res:
        res.append("D", {"F": np.eye(3) * 4, "sigma": np.full((3, 3), 3.0), "unjammed": 1.0})
    with ResultFile(out, resume=True) as res:  # reopened: nothing cut
        assert res.rows("D") == 4
        new = res.read("D", "unjammed")
        assert np.isnan(new[:3]).all() and new[3] == 1.0
        assert np.array_equal(res.read("D", "sigma")[:, 0, 0], [0, 1, 2, 3])
