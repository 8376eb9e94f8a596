"""``rvelab build granular|crystal|setups``: files in --out, counts printed beside the thesis's."""

import json

import numpy as np

from rvelab.cli import main
from rvelab.frame import Frame


def test_build_crystal_setup(tmp_path, capsys):
    assert main(["build", "crystal", "--setup", "fcc-4631", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "4631 atoms, 1202 frame atoms" in out
    assert "atoms" in out and "thesis" in out
    s = json.loads((tmp_path / "summary.json").read_text())
    assert (s["atoms"], s["frame"], s["lattice"]["type"]) == (4631, 1202, "fcc")
    assert s["thesis"] == {"atoms": 4631, "frame": 1202}
    fr = Frame.read(tmp_path / "rve.frame")
    assert len(fr.tags) == 1202 and len(fr.links) == s["links"] and len(fr.facets) == s["facets"]
    assert (tmp_path / "rve.data").read_text().count("\n") > 4631


def test_build_crystal_options(tmp_path):
    assert main(["build", "crystal", "--lattice", "triangular", "--nx", "8", "--ny", "6", "--a", "1.0",
                 "--vacancy", "4.5", "2.598", "--thickness", "0.6", "--out", str(tmp_path)]) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["atoms"] == 9 * 4 + 8 * 3 - 1 and s["dimension"] == 2 and s["thickness"] == 0.6


def test_build_granular(tmp_path):
    args = ["build", "granular", "--dimension", "2", "--n", "40", "--radii", "1", "2",
            "--packing-fraction", "0.8", "--seed", "4", "--compress-steps", "2000", "--out"]
    assert main(args + [str(tmp_path / "a")]) == 0
    s = json.loads((tmp_path / "a" / "summary.json").read_text())
    for key in ("atoms", "frame", "links", "volume", "packing_fraction", "seed"):
        assert key in s
    assert s["seed"] == 4 and abs(s["packing_fraction"] - 0.8) < 0.01
    assert main(args + [str(tmp_path / "b"), "--shape", "circle"]) == 0
    assert json.loads((tmp_path / "b" / "summary.json").read_text())["links"] == 0
    assert np.isclose(s["volume"], np.prod(np.diag(np.array(s["cell"]))))


def test_build_errors_name_the_value(tmp_path, capsys):
    assert main(["build", "granular", "--n", "10", "--out", str(tmp_path)]) == 2
    assert "missing --radii, --packing-fraction" in capsys.readouterr().err
    assert main(["build", "crystal", "--setup", "bcc", "--out", str(tmp_path)]) == 2
    assert "unknown setup 'bcc'; allowed: fcc-4631" in capsys.readouterr().err


def test_build_setups_lists_thesis_counts(capsys):
    assert main(["build", "setups"]) == 0
    out = capsys.readouterr().out
    assert "spheres-4076" in out and "frame 1242" in out and "tri-2910-void" in out
