"""FE²: a signal inside a load step checkpoints the iteration it reached, and a resume continues the step."""

import os
import signal
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from rvelab.scene import load_scene
from test_fe2 import square_scene

BIN = Path(sys.executable).parent
HERE = Path(__file__).resolve().parent
MEASURED = ("wall_time", "rank_cpu_time")


def checkpointed_scene(tmp_path, scheme, every):
    path = square_scene(tmp_path, load_steps=3, scheme=scheme)
    path.write_text(path.read_text() + f"\n[output]\ncheckpoint_iterations = {every}\n")
    return path


def assert_same_rows(a, b):
    with h5py.File(a) as ha, h5py.File(b) as hb:
        assert hb["fe2"]["F"].shape[0] == ha["fe2"]["F"].shape[0] == 4
        for k in ha["fe2"]:
            if k not in MEASURED:
                assert np.array_equal(ha["fe2"][k][()], hb["fe2"][k][()], equal_nan=True), k


def signal_after(FE2Run, monkeypatch, step, iteration, rank=None):
    """A real SIGTERM to this process once macro iteration ``iteration`` of load step ``step``
    has read its stresses (on ``rank`` only, if given)."""
    real = FE2Run._internal_force

    def then_signal(self, k, it, F):
        out = real(self, k, it, F)
        if (k, it) == (step, iteration) and rank in (None, self.comm.rank):
            os.kill(os.getpid(), signal.SIGTERM)
        return out

    monkeypatch.setattr(FE2Run, "_internal_force", then_signal)


# (scheme, iterations between checkpoints): load step 2 of the reduced square takes about
# 160 staggered and 6 quasi-Newton iterations, so the stop falls inside it
@pytest.mark.parametrize("scheme, every", [("staggered", 50), ("quasi-newton", 2)])
def test_a_signal_inside_a_load_step_is_kept_and_the_resume_continues_it_bit_for_bit(tmp_path, monkeypatch,
                                                                                      scheme, every):
    from rvelab.fe2.solver import FE2Run, run_fe2
    from rvelab.lifecycle import Interrupted

    scene = load_scene(checkpointed_scene(tmp_path, scheme, every))
    # the uninterrupted run checkpoints inside its steps too (every instance's next run is then a
    # full LAMMPS setup, as after a resume), so the two must agree to the last bit
    full = run_fe2(scene, tmp_path / "full.h5", progress=lambda *a: None)

    said = []
    signal_after(FE2Run, monkeypatch, step=2, iteration=every)
    part = tmp_path / "part.h5"
    with pytest.raises(Interrupted):
        run_fe2(scene, part, progress=said.append)
    assert f"stopped in load step 2 before macro iteration {every + 1}" in said[-1]
    with h5py.File(part) as h5:
        assert h5["fe2"]["F"].shape[0] == 2  # load steps 0 and 1 completed
        g = h5["checkpoint"]["in_step"]
        assert (g.attrs["step"], g.attrs["iteration"]) == (2, every + 1) and h5["checkpoint"].attrs["step"] == 1
        before = g.attrs["wall"], g.attrs["micro"]
    assert before[0] > 0 and before[1] > 0

    monkeypatch.undo()
    run_fe2(scene, part, resume=True, progress=lambda *a: None)
    assert_same_rows(full, part)
    with h5py.File(part) as h5:
        assert "in_step" not in h5["checkpoint"]  # the completed step's checkpoint replaced it
        assert h5["fe2"]["wall_time"][2] > before[0]  # the step's time counts both runs


def test_a_signal_to_one_rank_stops_both_at_the_same_iteration(tmp_path):
    """Under mpiexec -n 2, SIGTERM to rank 1 alone: both ranks checkpoint the same iteration
    and stop without MPI_Abort; resumed on two ranks, the run ends as the serial one does."""
    from rvelab.fe2.solver import run_fe2

    path = checkpointed_scene(tmp_path, "quasi-newton", 2)
    full = run_fe2(load_scene(path), tmp_path / "serial.h5", progress=lambda *a: None)
    part = tmp_path / "two.h5"
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    cmd = [str(BIN / "mpiexec"), "-n", "2", sys.executable, str(HERE / "fe2_signal_rank.py"), str(path), str(part)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode != 0 and "interrupted" in proc.stderr, proc.stderr[-2000:]
    assert "stopped in load step 2 before macro iteration 3" in proc.stdout, proc.stdout[-2000:]
    assert "MPI_Abort" not in proc.stderr and "ending every rank" not in proc.stderr, proc.stderr[-2000:]
    with h5py.File(part) as h5:
        assert h5["checkpoint"]["in_step"].attrs["iteration"] == 3
        assert len(h5["checkpoint"]["in_step"]["rank_cpu"]) == 2
    resume = [str(BIN / "mpiexec"), "-n", "2", str(BIN / "rvelab"), "run", str(path), "--out", str(part),
              "--resume", "--no-plot"]
    proc = subprocess.run(resume, capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert_same_rows(full, part)


def test_deferred_interrupts_record_the_first_signal_and_stop_at_the_second():
    from rvelab.signals import check_interrupt, deferred_interrupts, handled, interrupt_pending

    previous = signal.getsignal(signal.SIGTERM)
    with handled():
        with deferred_interrupts():
            os.kill(os.getpid(), signal.SIGTERM)
            assert interrupt_pending()
            check_interrupt()  # deferred: the run decides where it stops
            with pytest.raises(KeyboardInterrupt):
                os.kill(os.getpid(), signal.SIGTERM)
        with pytest.raises(KeyboardInterrupt):  # outside, the recorded signal is honoured
            check_interrupt()
    assert not interrupt_pending() and signal.getsignal(signal.SIGTERM) is previous  # all as before


def test_a_restart_written_before_the_restored_instance_ran_keeps_its_contact_history(tmp_path):
    """LAMMPS unpacks a granular contact history at a run's setup: a restart file written by an
    instance read from one, before it ran, would lack the history (the tangential springs start
    from zero: 5 % of P after 100 steps here). LammpsRVE gives back the file it read, or runs
    ``run 0`` first once set_F changed it."""
    from rvelab.fe2.comm import SerialComm
    from rvelab.fe2.farm import RVEFarm
    from rvelab.fe2.microstructure import load
    from rvelab.fe2.solver import micro_settings, run_fe2

    scene = load_scene(square_scene(tmp_path, load_steps=2))
    run_fe2(scene, tmp_path / "ref.h5", progress=lambda *a: None)  # to make the jammed reference RVE
    ref = load(tmp_path / "ref.work")
    micro = micro_settings(scene, float(np.mean(ref.rve.radii)))
    F1 = np.broadcast_to(np.diag([0.99, 1.005, 1.0]), (2, 3, 3)).copy()
    F2 = F1.copy()
    F2[:, 0, 1] = 0.01

    def farm(prefix, blobs=None):
        return RVEFarm(ref.rve, 2, micro, tmp_path, SerialComm(), 2, restart=blobs, prefix=prefix)

    a = farm("a")
    a.set_F(np.broadcast_to(np.eye(3), (2, 3, 3)))
    a.relax()
    a.ramp_to(F1, 100, 10)  # moving, with sliding contacts
    blobs = a.restart_blobs()
    for name in ("b", "c"):
        (tmp_path / f"{name}-0").mkdir()
        (tmp_path / f"{name}-0" / "rve.frame").write_bytes((tmp_path / "a-0" / "rve.frame").read_bytes())
    b = farm("b", blobs)
    again = b.restart_blobs()  # unchanged since it was read: the same file
    assert again == blobs
    b.set_F(a.F)
    c = farm("c", b.restart_blobs())  # changed by set_F: written after run 0
    c.set_F(a.F)
    try:
        for f in (a, b, c):
            f.ramp_to(F2, 100, 10)
        Pa, Pb, Pc = (f.first_piola() for f in (a, b, c))
        scale = np.abs(Pa).max()
        assert np.array_equal(Pa, Pb)
        assert np.abs(Pc - Pa).max() < 1e-8 * scale  # run 0's setup: round-off only
    finally:
        for f in (a, b, c):
            f.close()
