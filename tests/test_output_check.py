"""An output never replaces an input: ``--out`` that is (or links to) the scene, a file the scene reads, a
folder or a file that is not a result is refused (exit 2, the reason named) before anything is made; a
symbolic link to a result path writes its target."""

import os

import h5py
import pytest

from rvelab.cli import main
from test_bad_scenes import LJ, SCENES, write_scene


def assert_refused(capsys, scene, out, *words):
    """``rvelab run scene --out out`` exits 2 naming ``words``; nothing is made beside ``out``."""
    before = sorted(p.name for p in out.parent.iterdir()) if out.parent.exists() else []
    assert main(["run", str(scene), "--out", str(out), "--no-plot"]) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err, err
    assert "Traceback" not in err
    assert sorted(p.name for p in out.parent.iterdir()) == before  # no lock, no work folder, no copy


@pytest.mark.parametrize("how", ["same", "hard", "symbolic"])
def test_the_scene_file_is_never_the_output(tmp_path, capsys, how):
    scene = tmp_path / "s.toml"
    scene.write_text((SCENES / "granular-2d-quick.toml").read_text())
    text = scene.read_bytes()
    out = {"same": scene, "hard": tmp_path / "hard.h5", "symbolic": tmp_path / "link.h5"}[how]
    if how == "hard":
        os.link(scene, out)
    elif how == "symbolic":
        out.symlink_to(scene)
    assert_refused(capsys, scene, out, "the scene file", "which the run reads")
    assert scene.read_bytes() == text


@pytest.mark.parametrize("key", ["data", "frame"])
def test_a_file_the_scene_reads_is_never_the_output(tmp_path, capsys, key):
    scene = write_scene(tmp_path, LJ)
    target = tmp_path / f"rve.{key}"
    text = target.read_bytes()
    assert_refused(capsys, scene, target, f"[build] {key}", "which the run reads")
    assert target.read_bytes() == text


def test_a_load_table_is_never_the_output(tmp_path, capsys):
    scene = tmp_path / "fracture.toml"
    scene.write_text((SCENES / "al-lj-fracture-2d.toml").read_text())
    table = tmp_path / "al-lj-fracture-2d.F"
    table.write_text((SCENES / "al-lj-fracture-2d.F").read_text())
    text = table.read_bytes()
    assert_refused(capsys, scene, table, "[load] table")
    assert table.read_bytes() == text


def test_a_file_that_is_not_a_result_and_a_folder_are_refused(tmp_path, capsys):
    scene = tmp_path / "s.toml"
    scene.write_text((SCENES / "granular-2d-quick.toml").read_text())
    notes = tmp_path / "notes.h5"
    notes.write_text("my notes\n")
    assert_refused(capsys, scene, notes, "is not an rvelab result file")
    assert notes.read_text() == "my notes\n"
    plain = tmp_path / "plain.h5"
    with h5py.File(plain, "w") as h5:
        h5["x"] = 1.0
    assert_refused(capsys, scene, plain, "is not an rvelab result file")
    folder = tmp_path / "results"
    folder.mkdir()
    assert_refused(capsys, scene, folder, "is a folder", str(folder / "granular-2d-quick.h5"))


def test_a_symbolic_link_to_a_result_path_writes_its_target(tmp_path, capsys):
    """The link stays a link, and the target becomes the result (the atomic rename would otherwise put a
    regular file in the link's place and leave the target unwritten); a second run over it is accepted."""
    scene = tmp_path / "s.toml"
    scene.write_text((SCENES / "granular-2d-quick.toml").read_text())
    (tmp_path / "elsewhere").mkdir()
    target = tmp_path / "elsewhere" / "target.h5"
    link = tmp_path / "link.h5"
    link.symlink_to(target)
    for _ in range(2):
        assert main(["run", str(scene), "--out", str(link), "--no-plot"]) == 0
        assert link.is_symlink() and os.path.realpath(link) == str(target)
        with h5py.File(target) as h5:
            assert h5.attrs["scene_name"] == "granular-2d-quick" and len(h5["D"]["F"]) > 1


def test_a_signal_after_the_run_stops_only_the_plot_and_exits_0(tmp_path, capsys, monkeypatch):
    """A SIGTERM while the finished run is being plotted leaves the plot out and exits 0 (the results are
    complete), naming the file; the handlers before the run come back."""
    import signal
    import time

    from rvelab import cli

    def plot_until_stopped(result, png=None):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)
        raise AssertionError("the signal did not stop the plot")

    monkeypatch.setattr(cli, "_plot", plot_until_stopped)
    before = signal.getsignal(signal.SIGTERM)
    scene = tmp_path / "s.toml"
    scene.write_text((SCENES / "granular-2d-quick.toml").read_text().replace('run = ["D", "P", "S"]', 'run = ["D"]'))
    out = tmp_path / "r.h5"
    assert main(["run", str(scene), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert f"the results in {out} are complete" in captured.err and f"results: {out}" in captured.out
    assert signal.getsignal(signal.SIGTERM) == before
    with h5py.File(out) as h5:
        assert len(h5["D"]["F"]) > 1


def test_the_rvelab_process_exits_0_on_a_signal_once_its_results_are_written(tmp_path):
    import signal
    import subprocess
    import sys
    from pathlib import Path

    scene = tmp_path / "s.toml"
    scene.write_text((SCENES / "granular-2d-quick.toml").read_text().replace('run = ["D", "P", "S"]', 'run = ["D"]'))
    out = tmp_path / "r.h5"
    p = subprocess.Popen([str(Path(sys.executable).parent / "rvelab"), "run", str(scene), "--out", str(out),
                          "--no-plot"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in p.stdout:
        if line.startswith("results:"):
            p.send_signal(signal.SIGTERM)
            break
    assert p.wait(timeout=120) == 0, p.stderr.read()
