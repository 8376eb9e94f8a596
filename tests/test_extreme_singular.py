"""Near-singular F (det F = 1e-3): the fixes' refusal, and what they do with it when allowed.

The fixes refuse det F <= 0 and, by default, det F < 0.01 (keyword min_det):
from the fix command, from ``fix_modify ID F`` and from
``rvelab.library.set_F``, with a message naming the fix, the RVE, det F and
what is allowed; nothing is changed by a refused F.

With ``min_det 0`` det F = 1e-3 is accepted and remapped: isotropically
(F = 0.1 I) every distance shrinks tenfold, the energy jumps by ~1e7 eV, and
under D the relaxation cannot reach an equilibrium (the stress is finite but
enormous); under S the frame folds instead (the weak constraint keeps only
sum (x_q - O) (x) A_q), so the stress is near zero and only the frame volume
(column 19) far from det F |V| shows it. Uniaxially (F11 = 1e-3) the
shrink-wrapped box collapses and LAMMPS stops at the next run with a
neighbor-binning error that does not mention F. rvelab's drivers therefore
also refuse such F before it reaches a fix (rvelab.stability.check_deformation),
with a message naming det F, the principal stretch and its direction.
"""

import numpy as np
import pytest

from rvelab.errors import StabilityError
from rvelab.library import rve_outputs
from rvelab.stability import check_deformation
from rvelab.validate.crystal_rve import CrystalRVE

ISOTROPIC = 0.1 * np.eye(3)  # det 1e-3
UNIAXIAL = np.diag([1e-3, 1.0, 1.0])  # det 1e-3


def relaxed(kind, extra="min_det 0"):
    rve = CrystalRVE(3, kind, ftol=1e-6, extra=extra)
    rve.relax(np.eye(3))
    return rve


def set_f(rve, f):
    rve.lmp.command("fix_modify C F " + " ".join(repr(float(v)) for v in f.ravel()))


def refusal(fix, style, rve, det, min_det=0.01):
    """The pattern of the near-singular refusal of RVE (or RVEs) ``rve``."""
    return (rf"Fix {fix} \({style}\): {rve}: det F = {det} is below min_det = {min_det} \(F = \[.*\]\); "
            rf".*Allowed: det F >= min_det \(keyword min_det, default 0.01; min_det 0 accepts every det F > 0\)")


def test_near_singular_F_is_refused_by_fix_modify():
    with relaxed("D", extra="") as rve:
        volume = rve_outputs(rve.lmp, "C").volume
        for f in (ISOTROPIC, UNIAXIAL):
            with pytest.raises(Exception, match=refusal("C", "rve/linear", "RVE 1", "0.001")):
                set_f(rve, f)
            with pytest.raises(Exception, match=refusal("C", "rve/linear", "RVE 1", "0.001")):
                rve.lmp.command("fix_modify C F 1 " + " ".join(repr(float(v)) for v in f.ravel()))
        rve.lmp.command("run 0 post no")  # nothing was changed
        assert rve_outputs(rve.lmp, "C").volume == pytest.approx(volume, rel=1e-12)
        set_f(rve, np.diag([0.5, 1.0, 0.03]))  # det F = 0.015: allowed
        set_f(rve, np.eye(3))


def test_near_singular_F_is_refused_by_set_F(lmp, tmp_path):
    from systems import fcc_box_frame, lj_islands
    from test_coupled_stress import LJ_FCC_A

    from rvelab.errors import SetupError
    from rvelab.library import output_array, set_F

    ranges = lj_islands(lmp, [(0, 0, 0), (6, 0, 0), (0, 6, 1)])
    fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A, tag_ranges=ranges)
    lmp.command(f"fix C all rve/periodic frame {tmp_path / 'rve.frame'} penalty 40")
    lmp.command("run 0 post no")
    volume = output_array(lmp, "C")[:, 18].copy()
    fs = np.array([np.eye(3), ISOTROPIC, np.eye(3)])
    with pytest.raises(SetupError, match=r"set_F\(fix C\): (ERROR: )?" + refusal("C", "rve/periodic", "RVE 2", "0.001")):
        set_F(lmp, "C", fs)
    with pytest.raises(SetupError, match=refusal("C", "rve/periodic", "RVE 3", "0.001")):
        set_F(lmp, "C", UNIAXIAL, first=2)
    with pytest.raises(SetupError, match=refusal("C", "rve/periodic", "RVE 1", "0.008")):
        set_F(lmp, "C", 0.2 * np.eye(3))  # one F for all RVEs: the first one is named
    lmp.command("run 0 post no")  # nothing was changed by the refused calls
    np.testing.assert_allclose(output_array(lmp, "C")[:, 18], volume, rtol=1e-12)
    # a lower limit from the fix command lets the same F through
    lmp.command("unfix C")
    lmp.command(f"fix C all rve/periodic frame {tmp_path / 'rve.frame'} penalty 40 min_det 1e-4")
    set_F(lmp, "C", fs)
    with pytest.raises(SetupError, match=refusal("C", "rve/periodic", "RVE 2", "1e-05", "0.0001")):
        set_F(lmp, "C", np.diag([1e-5, 1.0, 1.0]), first=1)


def test_near_singular_F_is_refused_by_the_fix_command(lmp, tmp_path):
    from systems import fcc_box_frame, lj_islands
    from test_coupled_stress import LJ_FCC_A

    ranges = lj_islands(lmp, [(0, 0, 0), (6, 0, 0)])
    fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A, tag_ranges=ranges)
    frame = tmp_path / "rve.frame"
    iso = " ".join(repr(float(v)) for v in ISOTROPIC.ravel())
    with pytest.raises(Exception, match=refusal("S", r"rve/traction", r"RVEs 1..2 \(the same F for all\)", "0.001")):
        lmp.command(f"fix S all rve/traction frame {frame} F {iso}")
    with pytest.raises(Exception, match=refusal("D", r"rve/linear", r"RVEs 1..2 \(the same F for all\)",
                                                "0.001", "0.002")):
        lmp.command(f"fix D all rve/linear frame {frame} min_det 2e-3 F {iso}")
    with pytest.raises(Exception, match=r"Fix D \(rve/linear\): min_det must be >= 0, got -1"):
        lmp.command(f"fix D all rve/linear frame {frame} min_det -1")
    lmp.command(f"fix D all rve/linear frame {frame} F {iso} min_det 1e-3")  # at the limit: allowed


def test_det_not_positive_is_refused_by_the_fix():
    with relaxed("D") as rve:
        with pytest.raises(Exception, match=r"Fix C \(rve/linear\): det F must be > 0, got -0.001"):
            set_f(rve, np.diag([-1e-3, 1.0, 1.0]))


def test_isotropic_det_1e_3_is_accepted_and_meaningless():
    with relaxed("D") as rve:
        volume = rve.rve.volume
        set_f(rve, ISOTROPIC)
        rve.lmp.command("run 0 post no")  # accepted: the remap shrinks every distance tenfold
        assert rve.lmp.get_natoms() == rve.natoms
        assert rve.lmp.get_thermo("pe") > 1e6  # eV, from about -560
        rve.lmp.command("minimize 0 1e-6 1000 10000")
        o = rve_outputs(rve.lmp, "C")
        assert np.all(np.isfinite(o.sigma)) and np.abs(o.sigma).max() > 1e3  # eV/Å^3: finite, absurd
        assert rve.lmp.get_thermo("fnorm") > 1.0  # no equilibrium within 1000 iterations
        assert o.volume == pytest.approx(1e-3 * volume, rel=1e-12)
    with relaxed("S") as rve:
        volume = rve.rve.volume
        set_f(rve, ISOTROPIC)
        rve.lmp.command("minimize 0 1e-6 1000 10000")
        o = rve_outputs(rve.lmp, "C")
        # the frame folds: small stress, and a frame volume far from det F |V|
        assert np.abs(o.sigma).max() < 0.1
        assert abs(o.volume - 1e-3 * volume) > 100 * 1e-3 * volume


def test_traction_reports_an_inverted_frame(tmp_path):
    """Under det F = 1e-3, allowed by min_det 0, the S frame turns inside out (enclosed volume < 0). The
    user asked for that F, so the fix does not stop the run: it warns once, naming the RVE, the volume it
    encloses and det F |V|, and says the stress is not meaningful."""
    log = tmp_path / "log.lammps"
    rve = CrystalRVE(3, "S", penalty=1.0, ftol=1e-6, workdir=tmp_path, extra="min_det 0", log=str(log))
    rve.lmp.command("minimize 0 1e-6 10000 100000")
    reference = rve.rve.volume
    set_f(rve, ISOTROPIC)
    rve.lmp.command("minimize 0 1e-6 1000 10000")  # goes on
    volume = rve_outputs(rve.lmp, "C").volume
    rve.close()
    warned = [line for line in log.read_text().splitlines()
              if line.startswith("WARNING") and "Fix C (rve/traction)" in line]
    assert volume < 0  # the frame is inverted
    assert len(warned) == 1, warned  # said once, not every step
    assert "RVE 1 encloses volume -" in warned[0] and "not meaningful" in warned[0]
    assert f"det F |V| = {1e-3 * reference:.6g}" in warned[0]


def test_uniaxial_det_1e_3_stops_lammps_without_naming_F():
    with relaxed("P") as rve:
        set_f(rve, UNIAXIAL)
        with pytest.raises(Exception, match="box size << cutoff"):
            rve.lmp.command("run 0 post no")


@pytest.mark.parametrize("f, word", [(ISOTROPIC, "smallest"), (UNIAXIAL, "smallest"),
                                     (np.diag([3.0, 1.0, 1.0]), "largest")])
def test_rvelab_refuses_it_with_a_clear_message(f, word):
    with pytest.raises(StabilityError, match=rf"det F = .*the {word} principal stretch .* apply it in increments"):
        check_deformation(f)
    with CrystalRVE(2, "D") as rve:
        with pytest.raises(StabilityError, match=r"CrystalRVE\(2, D\) at F = .*det F"):
            rve.relax(f)


def test_the_extreme_cases_of_the_other_tests_are_accepted():
    shear = np.eye(3)
    shear[0, 1] = 1.0
    for f in (shear, 0.7 ** (1 / 3) * np.eye(3), np.diag([-1.0, -1.0, 1.0])):
        check_deformation(f)
    with pytest.raises(StabilityError, match="det F must be > 0"):
        check_deformation(np.diag([-1.0, 1.0, 1.0]))
