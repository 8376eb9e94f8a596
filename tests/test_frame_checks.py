"""Frames are checked for what they claim when the fix is created (doc/rve_fix_common.rst, "Frame checks").

A table of bad frames, each made from a good builder frame by one change, is
refused under D, P and S with a message naming the fix, the frame file and
the line; good frames of every kind (3D and 2D, builder-made, islands,
re-referenced after a free relaxation, hand-made) are accepted; the plain
``lmp`` of the wheel exits non-zero with the message on a bad deck.
"""

import copy
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rvelab.build import area_vectors, enclosed_volume, fcc_cube, islands, triangular_lattice
from rvelab.engine import commands
from rvelab.errors import SetupError
from rvelab.frame import Frame, RVEInfo
from rvelab.library import output_array

LJ_FCC_A = 1.5496
STYLES = {"D": "rve/linear", "P": "rve/periodic", "S": "rve/traction"}
BIN = Path(sys.executable).parent


def cube():
    return fcc_cube(3, LJ_FCC_A)  # 172 atoms, 110 frame atoms, 216 facets, |V| = 100.4668


def lattice2d():
    return triangular_lattice(8, 7, 1.1225)  # 2D, 29 frame atoms and segments


def setup(lmp, path, dim):
    commands(lmp, ["units lj", f"dimension {dim}", "atom_style atomic", "atom_modify map array",
                   f"boundary s s {'p' if dim == 2 else 's'}", f"read_data {path}",
                   "pair_style zero 2.0", "pair_coeff * *"])


def section_line(path, section, j):
    """1-based line of entry j of a section in a file written by Frame.write."""
    lines = Path(path).read_text().splitlines()
    return lines.index(section) + 1 + 3 + j  # name, blank, comment, then the entries


def fix(lmp, c, frame, options=""):
    commands(lmp, f"fix {c} all {STYLES[c]} frame {frame} {options}".strip())


# -- the table: (name, dimension, mutation of the frame, constraints, message) -----------------
def half_facets(fr, rve):
    n = len(fr.facets) // 2
    fr.facets, fr.facet_rve = fr.facets[:n], fr.facet_rve[:n]
    return r"line \d+: the frame surface of RVE 1 is not closed: edge \d+-\d+ of facet .* belongs to no " \
           r"other facet \(\d+ open edges in all"


def repeated_vertex(fr, rve):
    fr.facets[7] = [fr.facets[7][0], fr.facets[7][1], fr.facets[7][1]]
    return r"line {facet7}: facet repeats vertex tag \d+: a degenerate facet"


def flipped_facet(fr, rve):
    fr.facets[7] = fr.facets[7][[0, 2, 1]]
    return r"line {facet7}: facet \d+ \d+ \d+ of RVE 1 runs the wrong way round .* counter-clockwise seen from outside"


def inward(fr, rve):
    fr.facets = fr.facets[:, ::-1].copy()
    return r"line {rve0}: the facets of RVE 1 enclose volume -100.466804\d* <= 0 .* oriented inward"


def wrong_vertex(fr, rve):
    """A surface atom replaced in all its facets by its inner neighbour: closed, 0.5-1 % less volume."""
    x = rve.positions
    surface = np.unique(fr.facets)
    lo, hi = x.min(axis=0), x.max(axis=0)
    face_centre = np.array([lo[0], 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])])
    v = surface[np.argmin(np.linalg.norm(x[surface - 1] - face_centre, axis=1))]
    inner = np.setdiff1d(np.arange(1, len(x) + 1), fr.tags)
    w = inner[np.argmin(np.linalg.norm(x[inner - 1] - x[v - 1], axis=1))]
    fr.facets = np.where(fr.facets == v, w, fr.facets)
    fr.tags = np.append(fr.tags, w)
    fr.rve = np.append(fr.rve, 0)
    fr.area = None
    local = np.searchsorted(np.unique(fr.facets), fr.facets)
    vol = enclosed_volume(x[np.unique(fr.facets) - 1], local, 3)
    assert 1e-3 < 1 - vol / fr.rves[0].volume < 1e-2  # what the hostile tester saw: 0.5 %
    return r"line {rve0}: RVE 1 gives \|V\| = 100.4668041 but its facets enclose volume 99\.\d+ .*relative " \
           r"difference 0\.00\d+, allowed frame_tol = 1e-06"


def nan_area(fr, rve):
    fr.area[5, 1] = np.nan
    return r"line {atom5}: expected a finite number for area, got 'nan'"


def inf_volume(fr, rve):
    fr.rves[0].volume = np.inf
    return r"line {rve0}: expected a finite number for volume, got 'inf'"


def volume_one(fr, rve):
    fr.rves[0].volume = 1.0
    return r"line {rve0}: RVE 1 gives \|V\| = 1 but its facets enclose volume 100.4668041 at the reference " \
           r"positions \(relative difference 0.99\d*, allowed frame_tol = 1e-06\)"


def wrong_area(fr, rve):
    fr.area[9] *= 1.01
    return r"line {atom9}: the area vector \(.*\) of frame atom \d+ is not the one its facets give, \(.*\) at " \
           r"the reference positions \(difference 0.0\d+ of the largest \|A_q\| of RVE 1"


def tag_beyond(fr, rve):
    big = 2**31 + 172  # wraps to 172 in a 32-bit tagint
    fr.rves[0].tag_range = (1, big)
    return r"line {rve0}: tag_hi 2147483820 is beyond the largest atom tag of this LAMMPS build, 2147483647 " \
           r"\(32-bit tagint\)"


def atom_tag_beyond(fr, rve):
    fr.tags[3] = 2**32 + 4  # wraps to 4
    return r"line {atom3}: tag 4294967300 is beyond the largest atom tag of this LAMMPS build"


def no_facets(fr, rve):
    fr.facets, fr.facet_rve = np.zeros((0, fr.dimension), dtype=int), np.zeros(0, dtype=int)
    return r"line {rve0}: RVE 1 has no facets; the traction constraint needs a closed frame surface for every " \
           r"RVE: a Facets section of (triangles|segments)"


def open_polygon(fr, rve):
    fr.facets, fr.facet_rve = fr.facets[1:], fr.facet_rve[1:]
    return r"line {facet\d}: the frame polygon of RVE 1 is not closed: no segment (starts|ends) at tag \d+"


def flipped_segment(fr, rve):
    fr.facets[4] = fr.facets[4][::-1]
    return r"line {facet4}: segment \d+ \d+ of RVE 1 runs the wrong way round"


def area_2d_off(fr, rve):
    fr.rves[0].volume *= 1.005
    return r"line {rve0}: RVE 1 gives \|V\| = [\d.]+ but its facets enclose area [\d.]+ .*relative difference " \
           r"0.00[45]\d*"


def extra_link(fr, rve):
    """A link between two frame atoms of one face: no periodic pair (the change of P's stress was silent)."""
    x = rve.positions
    face = [t for t in fr.tags if abs(x[t - 1, 0] - x[fr.tags - 1, 0].min()) < 1e-9]
    fr.links = np.vstack([fr.links, [face[0], face[1]]])
    return r"line {link_last}: link \d+ \d+: X\+ - X- = \(.*\) is no periodic translation of RVE 1 \(t1 = .*\); " \
           r"a link joins a frame atom to its periodic image"


def duplicated_link(fr, rve):
    fr.links = np.vstack([fr.links, fr.links[3]])
    return r"line {link_last}: link \d+ \d+ is given twice \(first at line {link3}\); every periodic pair is " \
           r"linked once"


def reversed_link(fr, rve):
    fr.links = np.vstack([fr.links, fr.links[3][::-1]])
    return r"line {link_last}: link \d+ \d+ is given twice \(first at line {link3}\)"


def link_to_interior(fr, rve):
    inner = next(t for t in range(1, len(rve.positions) + 1) if t not in set(fr.tags.tolist()))
    fr.links = np.vstack([fr.links, [fr.links[0][0], inner]])
    return r"line {link_last}: tag \d+ is not a frame atom \(not listed in Frame Atoms\)"


CASES = [
    ("link between two atoms of one face", 3, extra_link, "DPS"),
    ("link between two atoms of one face, 2D", 2, extra_link, "DPS"),
    ("link given twice", 3, duplicated_link, "DPS"),
    ("link given twice, reversed, 2D", 2, reversed_link, "DPS"),
    ("link to an interior atom", 3, link_to_interior, "DPS"),
    ("half facets missing", 3, half_facets, "DPS"),
    ("repeated vertex", 3, repeated_vertex, "DPS"),
    ("flipped facet", 3, flipped_facet, "DPS"),
    ("all facets inward", 3, inward, "DPS"),
    ("wrong vertex, volume -0.5 %", 3, wrong_vertex, "DP"),
    ("NaN area vector", 3, nan_area, "DPS"),
    ("inf volume", 3, inf_volume, "DPS"),
    ("|V| = 1", 3, volume_one, "DPS"),
    ("area vector 1 % off", 3, wrong_area, "DPS"),
    ("tag_hi beyond 2^31", 3, tag_beyond, "DPS"),
    ("frame atom tag beyond 2^32", 3, atom_tag_beyond, "DPS"),
    ("S without facets", 3, no_facets, "S"),
    ("S without facets, 2D", 2, no_facets, "S"),
    ("2D polygon open", 2, open_polygon, "DPS"),
    ("2D segment flipped", 2, flipped_segment, "DPS"),
    ("2D |V| 0.5 % off", 2, area_2d_off, "DPS"),
]


def lines_of(path, fr):
    keys = {f"rve{k}": section_line(path, "RVEs", k) for k in range(len(fr.rves))}
    for j in range(min(10, len(fr.tags))):
        keys[f"atom{j}"] = section_line(path, "Frame Atoms", j)
    for j in range(min(10, len(fr.facets))):
        keys[f"facet{j}"] = section_line(path, "Facets", j)
    for j in range(min(10, len(fr.links))):
        keys[f"link{j}"] = section_line(path, "Links", j)
    if len(fr.links):
        keys["link_last"] = section_line(path, "Links", len(fr.links) - 1)
    return keys


@pytest.mark.parametrize("name, dim, mutate, constraints", CASES, ids=[c[0] for c in CASES])
def test_bad_frame_is_refused_with_file_and_line(lmp_factory, tmp_path, name, dim, mutate, constraints):
    rve = cube() if dim == 3 else lattice2d()
    rve.write_data(tmp_path / "rve.data")
    fr = copy.deepcopy(rve.frame)
    pattern = mutate(fr, rve)
    path = tmp_path / "bad.frame"
    fr.write(path)
    keys = lines_of(path, fr)
    if "{facet\\d}" in pattern:
        pattern = pattern.replace("{facet\\d}", "(" + "|".join(str(keys[f"facet{j}"]) for j in range(2)) + ")")
    pattern = pattern.format(**keys)
    for c in constraints:
        lmp = lmp_factory()
        setup(lmp, tmp_path / "rve.data", dim)
        with pytest.raises(SetupError, match=rf"Fix {c} \({STYLES[c]}\): frame file {path} " + pattern):
            fix(lmp, c, path)


def test_tagint_of_this_build_is_32_bit(lmp):
    """The tag cases of the table name 2^31 - 1: the wheel's LAMMPS is built with 32-bit tags."""
    assert lmp.extract_setting("tagint") == 4


# -- good frames --------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["cube", "cube with thick frame", "2D lattice", "2D lattice with void", "islands"])
def test_builder_frames_are_accepted(lmp_factory, tmp_path, kind):
    rve = {"cube": cube, "2D lattice": lattice2d,
           "cube with thick frame": lambda: fcc_cube(3, LJ_FCC_A, thickness=1.0),
           "2D lattice with void": lambda: triangular_lattice(12, 10, 1.1225, void=(6.0, 5.0, 2.0, 1.5)),
           "islands": lambda: islands(fcc_cube(2, LJ_FCC_A), 3, 3.0)}[kind]()
    rve.write(tmp_path)
    for c in "DPS":
        lmp = lmp_factory()
        setup(lmp, tmp_path / "rve.data", rve.dimension)
        fix(lmp, c, tmp_path / "rve.frame")
        commands(lmp, "run 0 post no")
        np.testing.assert_allclose(output_array(lmp, c)[:, 18], [r.volume for r in rve.frame.rves], rtol=1e-12)


def test_rereferenced_frame_is_accepted_and_the_built_one_refused(lmp_factory, tmp_path):
    """After a free relaxation the built frame's |V| is the unrelaxed lattice's: refused; its
    re-referenced frame (rvelab.builders.surface.rereferenced, as LammpsRVE relax_free writes it) passes."""
    from rvelab.builders.surface import rereferenced

    rve = cube()
    rve.write(tmp_path)
    relax = ["pair_style lj/cut 2.5", "pair_coeff 1 1 1.0 1.0", "minimize 0 1e-10 5000 50000"]
    lmp = lmp_factory()
    setup(lmp, tmp_path / "rve.data", 3)
    commands(lmp, relax)
    line = section_line(tmp_path / "rve.frame", "RVEs", 0)
    with pytest.raises(SetupError, match=rf"line {line}: RVE 1 gives \|V\| = 100.4668041 but its facets enclose "
                                         r"volume"):
        fix(lmp, "S", tmp_path / "rve.frame")
    x = np.ctypeslib.as_array(lmp.gather_atoms("x", 1, 3), shape=(3 * 172,)).reshape(172, 3).copy()
    rereferenced(Frame.read(tmp_path / "rve.frame"), x).write(tmp_path / "reference.frame")
    for c in "DPS":
        lmp = lmp_factory()
        setup(lmp, tmp_path / "rve.data", 3)
        commands(lmp, relax)
        fix(lmp, c, tmp_path / "reference.frame")


def test_lammps_rve_relax_free_is_accepted(tmp_path):
    from rvelab.lammps_rve import LammpsRVE

    cube().write(tmp_path)
    with LammpsRVE("S", tmp_path / "rve.frame", data=tmp_path / "rve.data",
                   interactions=["pair_style lj/cut 2.5", "pair_coeff 1 1 1.0 1.0"], relax_free=1e-10) as sim:
        assert sim.output().volume == pytest.approx(Frame.read(tmp_path / "reference.frame").rves[0].volume, rel=1e-14)


def tetrahedron(tmp_path, facets, volume=4.0 / 3.0, area=True):
    """Five atoms: a tetrahedron A B C D and M, the midpoint of A B; a hand-made frame of them."""
    x = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0, 2], [1, 0, 0]], dtype=float)
    facets = np.asarray(facets)
    fr = Frame(3, [RVEInfo(volume, (0.5, 0.5, 0.5), (1, 5))], [1, 2, 3, 4, 5],
               area=area_vectors(x, facets - 1) if area else None, facets=facets)
    fr.write(tmp_path / "tet.frame")
    lines = ["tetrahedron", "", "5 atoms", "1 atom types", "", "-1 3 xlo xhi", "-1 3 ylo yhi", "-1 3 zlo zhi",
             "", "Masses", "", "1 1.0", "", "Atoms # atomic", ""]
    lines += [f"{i + 1} 1 {p[0]} {p[1]} {p[2]}" for i, p in enumerate(x)]
    (tmp_path / "tet.data").write_text("\n".join(lines) + "\n")
    return tmp_path / "tet.frame"


A, B, C, D, M = 1, 2, 3, 4, 5


SPLIT = [[A, C, M], [M, C, B], [A, M, D], [M, B, D], [A, D, C], [B, C, D]]  # both faces at A B split at M


def test_hand_made_frame_is_accepted(lmp, tmp_path):
    frame = tetrahedron(tmp_path, SPLIT)
    setup(lmp, tmp_path / "tet.data", 3)
    fix(lmp, "S", frame)


def test_zero_area_facet_in_a_closed_surface_is_refused(lmp, tmp_path):
    # A B D split at M, A C B not: the zero-area triangle A B M closes the surface
    frame = tetrahedron(tmp_path, [[A, C, B], [A, M, D], [M, B, D], [A, D, C], [B, C, D], [A, B, M]])
    setup(lmp, tmp_path / "tet.data", 3)
    line = section_line(frame, "Facets", 5)
    with pytest.raises(SetupError, match=rf"frame file {frame} line {line}: triangle 1 2 5 of RVE 1 has area 0 "
                                         r"\(longest edge 2\) at the reference positions: a degenerate facet"):
        fix(lmp, "D", frame)


def test_frame_tol_loosens_the_volume_and_area_checks(lmp_factory, tmp_path):
    frame = tetrahedron(tmp_path, SPLIT, volume=1.3334)
    lmp = lmp_factory()
    setup(lmp, tmp_path / "tet.data", 3)
    with pytest.raises(SetupError, match=r"relative difference [45][.\d]*e-05, allowed frame_tol = 1e-06"):
        fix(lmp, "D", frame)
    fix(lmp, "D", frame, "frame_tol 1e-4")
    with pytest.raises(SetupError, match=r"Fix D \(rve/linear\): frame_tol must be > 0, got 0"):
        fix(lmp, "D", frame, "frame_tol 0")


def test_mixed_area_lines_are_refused(lmp, tmp_path):
    rve = cube()
    rve.write(tmp_path)
    lines = (tmp_path / "rve.frame").read_text().splitlines()
    j = section_line(tmp_path / "rve.frame", "Frame Atoms", 4)
    lines[j - 1] = " ".join(lines[j - 1].split()[:2])
    (tmp_path / "bad.frame").write_text("\n".join(lines) + "\n")
    setup(lmp, tmp_path / "rve.data", 3)
    with pytest.raises(SetupError, match=rf"line {j}: frame atom entry gives no area vector, the one at line "
                                         rf"{j - 4} does"):
        fix(lmp, "D", tmp_path / "bad.frame")


def test_restart_checks_the_stored_reference(lmp_factory, tmp_path):
    """Re-specified after read_restart, the fix checks the reference positions the restart restores
    (at its first run), not the deformed current ones; a bad frame is still refused there."""
    rve = cube()
    rve.write(tmp_path)
    lmp = lmp_factory()
    setup(lmp, tmp_path / "rve.data", 3)
    commands(lmp, ["pair_style lj/cut 2.5", "pair_coeff 1 1 1.0 1.0"])
    fix(lmp, "D", tmp_path / "rve.frame", "F 0.97 0 0 0 1 0 0 0 1")
    commands(lmp, ["run 0 post no", f"write_restart {tmp_path / 'r.restart'}"])
    bad = copy.deepcopy(rve.frame)
    bad.rves[0].volume = 1.0
    bad.write(tmp_path / "bad.frame")
    line = section_line(tmp_path / "bad.frame", "RVEs", 0)
    for frame, ok in (("rve.frame", True), ("bad.frame", False)):
        lmp = lmp_factory()
        commands(lmp, [f"read_restart {tmp_path / 'r.restart'}", "pair_style lj/cut 2.5", "pair_coeff 1 1 1.0 1.0"])
        fix(lmp, "D", tmp_path / frame)
        if ok:
            commands(lmp, "run 0 post no")
            assert output_array(lmp, "D")[0, 18] == pytest.approx(0.97 * rve.frame.rves[0].volume, rel=1e-12)
        else:
            with pytest.raises(SetupError, match=rf"line {line}: RVE 1 gives \|V\| = 1 but its facets enclose "
                                                 r"volume 100"):
                commands(lmp, "run 0 post no")


def test_plain_lmp_exits_with_the_message(tmp_path):
    rve = cube()
    rve.write(tmp_path)
    fr = copy.deepcopy(rve.frame)
    fr.rves[0].volume = 1.0
    fr.write(tmp_path / "bad.frame")
    (tmp_path / "bad.lmp").write_text("units lj\natom_style atomic\nboundary s s s\nread_data rve.data\n"
                                      "pair_style lj/cut 2.5\npair_coeff 1 1 1.0 1.0\n"
                                      "fix D all rve/linear frame bad.frame F 0.99 0 0 0 1 0 0 0 1\n"
                                      "run 10\nprint \"RVELAB sigma11 $(f_D[1])\"\n")
    env = {k: v for k, v in os.environ.items() if k not in ("LD_LIBRARY_PATH", "LAMMPS_PLUGIN_PATH")}
    run = subprocess.run([str(BIN / "lmp"), "-in", "bad.lmp", "-log", "none"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=120)
    out = run.stdout + run.stderr
    assert run.returncode > 0, (run.returncode, out[-2000:])  # an error exit, not a signal (segfault)
    line = section_line(tmp_path / "bad.frame", "RVEs", 0)
    assert f"ERROR: Fix D (rve/linear): frame file bad.frame line {line}: RVE 1 gives |V| = 1 but its facets enclose " \
           "volume 100.4668041" in out
    assert "RVELAB sigma11" not in out and "Segmentation" not in out
