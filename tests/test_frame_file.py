"""Frame files: Python writer/reader round trip and the fix's refusal of bad frames."""

import numpy as np
import pytest

from rvelab.engine import commands
from rvelab.errors import SetupError
from rvelab.frame import Frame, RVEInfo

HEADER = "rvelab frame file: hand-made\n3 dimension\n1 rves\n"


def four_atoms(lmp):
    lmp.commands_string("""
        units lj
        atom_style atomic
        boundary f f f
        region box block -5 5 -5 5 -5 5
        create_box 1 box
        create_atoms 1 single 0 0 0
        create_atoms 1 single 1 0 0
        create_atoms 1 single 0 1 0
        create_atoms 1 single 0 0 1
        mass 1 1.0
        pair_style zero 1.0
        pair_coeff * *
        group some id 1 2 3
    """)


def refuse(lmp, tmp_path, text, match, group="all"):
    path = tmp_path / "bad.frame"
    path.write_text(text)
    with pytest.raises(SetupError, match=match):
        commands(lmp, f"fix D {group} rve/linear frame {path} penalty 1.0")


def test_roundtrip(tmp_path):
    frame = Frame(
        3,
        [RVEInfo(8.5, (0.5, 0.25, 0.125), (1, 10)), RVEInfo(3.0, (9.0, 9.0, 9.0), (11, 20))],
        tags=[1, 2, 3, 11, 12],
        rve=[0, 0, 0, 1, 1],
        area=np.arange(15.0).reshape(5, 3) / 7,
        links=[[1, 2], [11, 12]],
        facets=[[1, 2, 3]],
        facet_rve=[0],
    )
    frame.write(tmp_path / "f.frame")
    back = Frame.read(tmp_path / "f.frame")
    assert back.rves == frame.rves
    for name in ("tags", "rve", "area", "links", "facets", "facet_rve"):
        np.testing.assert_array_equal(getattr(back, name), getattr(frame, name))


def test_unknown_tag_is_refused_with_line(lmp, tmp_path):
    four_atoms(lmp)
    text = HEADER + "3 frame atoms\n\nRVEs\n\n1 1.0 0 0 0 1 9\n\nFrame Atoms\n\n1 1\n7 1\n2 1\n"
    refuse(lmp, tmp_path, text, r"line 13: atom tag 7 does not exist")


def test_tag_outside_group_is_refused_with_line(lmp, tmp_path):
    four_atoms(lmp)
    text = HEADER + "2 frame atoms\n\nRVEs\n\n1 1.0 0 0 0 1 3\n\nFrame Atoms\n\n1 1\n4 1\n"
    # tag 4 is outside the RVE's tag range 1..3
    refuse(lmp, tmp_path, text, r"line 13: tag 4 is outside the tag range 1..3", group="some")
    text = HEADER + "2 frame atoms\n\nRVEs\n\n1 1.0 0 0 0 1 4\n\nFrame Atoms\n\n1 1\n4 1\n"
    refuse(lmp, tmp_path, text, r"line 13: atom tag 4 is not in fix group some", group="some")


def test_duplicate_tag_is_refused_with_both_lines(lmp, tmp_path):
    four_atoms(lmp)
    text = HEADER + "3 frame atoms\n\nRVEs\n\n1 1.0 0 0 0 1 4\n\nFrame Atoms\n\n1 1\n2 1\n1 1\n"
    refuse(lmp, tmp_path, text, r"line 14: duplicate frame atom tag 1 \(first given at line 12\)")


def test_wrong_counts_are_refused_with_line(lmp, tmp_path):
    four_atoms(lmp)
    short = HEADER + "3 frame atoms\n\nRVEs\n\n1 1.0 0 0 0 1 4\n\nFrame Atoms\n\n1 1\n2 1\n"
    refuse(lmp, tmp_path, short, r"section 'Frame Atoms' has 2 entries, the header says 3")
    long = HEADER + "1 frame atoms\n\nRVEs\n\n1 1.0 0 0 0 1 4\n\nFrame Atoms\n\n1 1\n2 1\n"
    refuse(lmp, tmp_path, long, r"line 13: '2 1' is neither a section name")
    links = HEADER + "2 frame atoms\n2 links\n\nRVEs\n\n1 1.0 0 0 0 1 4\n\nFrame Atoms\n\n1 1\n2 1\n\nLinks\n\n1 2\n"
    refuse(lmp, tmp_path, links, r"section 'Links' has 1 entries, the header says 2")


def test_link_to_non_frame_atom_is_refused(lmp, tmp_path):
    four_atoms(lmp)
    text = (HEADER + "2 frame atoms\n1 links\n\nRVEs\n\n1 1.0 0 0 0 1 4\n\nFrame Atoms\n\n1 1\n2 1\n"
            "\nLinks\n\n1 3\n")
    refuse(lmp, tmp_path, text, r"line 18: tag 3 is not a frame atom")


def test_not_a_frame_file(lmp, tmp_path):
    four_atoms(lmp)
    refuse(lmp, tmp_path, "LAMMPS data file\n\n4 atoms\n", r"line 1: first line must start with 'rvelab frame'")


def test_dimension_mismatch(lmp, tmp_path):
    four_atoms(lmp)
    text = "rvelab frame\n2 dimension\n1 rves\n1 frame atoms\n\nRVEs\n\n1 1.0 0 0 0 1 4\n\nFrame Atoms\n\n1 1\n"
    refuse(lmp, tmp_path, text, r"is for dimension 2, the simulation has 3")
