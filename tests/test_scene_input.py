"""A scene file that is not UTF-8, has a byte-order mark, is empty or has a key outside any section: one clear
message (exit 2, no traceback, nothing written) from ``rvelab check`` and ``rvelab run``, or accepted."""

import pytest

from rvelab.cli import main
from test_bad_scenes import SCENES

TEXT = (SCENES / "granular-2d-quick.toml").read_text()


def refused(tmp_path, capsys, data, *words):
    scene = tmp_path / "s.toml"
    scene.write_bytes(data)
    for command in (["check", str(scene)], ["run", str(scene), "--out", str(tmp_path / "r.h5"), "--no-plot"]):
        assert main(command) == 2
        err = capsys.readouterr().err
        assert "Traceback" not in err and all(w in err for w in words), err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_latin_1_is_named_with_its_line_and_column(tmp_path, capsys):
    data = TEXT.replace("[scene]", "# Dettmar's sch\u00e9ma\n[scene]", 1).encode("latin-1")
    line = TEXT[:TEXT.index("[scene]")].count("\n") + 1
    refused(tmp_path, capsys, data, "not UTF-8", "byte 0xe9", f"line {line}, column 16", "save it as UTF-8")


def test_binary_is_not_utf_8(tmp_path, capsys):
    refused(tmp_path, capsys, bytes(range(256)) * 4, "not UTF-8", "byte 0x80 at line 2, column 118")  # 0x0a ends line 1


def test_empty_and_a_key_outside_any_section(tmp_path, capsys):
    refused(tmp_path, capsys, b"", "the scene is empty", "[scene] with kind")
    refused(tmp_path, capsys, ("foo = 1\n" + TEXT).encode(), "'foo = ...' stands outside any section")


def test_a_byte_order_mark_is_skipped(tmp_path, capsys):
    scene = tmp_path / "s.toml"
    scene.write_bytes(b"\xef\xbb\xbf" + TEXT.encode())
    assert main(["check", str(scene)]) == 0, capsys.readouterr().err


@pytest.fixture(scope="module")
def granular_data(tmp_path_factory):
    """A 30-disc packing written as [build] data + frame, and a scene that runs it."""
    from rvelab.build import granular_rve, periodic_packing

    out = tmp_path_factory.mktemp("rve")
    granular_rve(periodic_packing(30, (0.8, 1.2), 0.7, dimension=2, seed=3)).write(out)
    text = TEXT.split("[build]")[0] + f'[build]\ndata = "rve.data"\nframe = "rve.frame"\n\n' + \
        "[" + TEXT.split("[build]")[1].split("\n[", 1)[1]
    return out, text


def data_scene(tmp_path, granular_data, edit):
    """The granular data scene in tmp_path with its data file changed by ``edit`` (lines -> lines)."""
    rve, text = granular_data
    lines = (rve / "rve.data").read_text().splitlines()
    (tmp_path / "rve.data").write_text("\n".join(edit(lines)) + "\n")
    (tmp_path / "rve.frame").write_text((rve / "rve.frame").read_text())
    scene = tmp_path / "s.toml"
    scene.write_text(text)
    return scene


def atom_row(lines, k=0):
    """Index of the ``k``-th row of the Atoms section."""
    start = next(i for i, line in enumerate(lines) if line.startswith("Atoms"))
    return [i for i in range(start + 1, len(lines)) if lines[i].split()][k]


@pytest.mark.parametrize("value", ["-1.0", "0", "nan", "inf"])
def test_a_particle_without_a_positive_finite_diameter_is_named_with_file_and_line(tmp_path, capsys,
                                                                                   granular_data, value):
    def edit(lines):
        i = atom_row(lines, 4)
        words = lines[i].split()
        lines[i] = " ".join(words[:2] + [value] + words[3:])
        edit.line, edit.atom = i + 1, words[0]
        return lines

    scene = data_scene(tmp_path, granular_data, edit)
    assert main(["check", str(scene)]) == 2
    err = capsys.readouterr().err
    assert f"rve.data, line {edit.line}: atom {edit.atom}'s diameter is" in err and "positive finite" in err, err


def test_two_particles_at_one_place_are_named_with_both_ids(tmp_path, capsys, granular_data):
    def edit(lines):
        a, b = atom_row(lines, 2), atom_row(lines, 7)
        wa, wb = lines[a].split(), lines[b].split()
        lines[b] = " ".join(wb[:4] + wa[4:7] + wb[7:])
        edit.ids = (wa[0], wb[0])
        return lines

    scene = data_scene(tmp_path, granular_data, edit)
    assert main(["run", str(scene), "--out", str(tmp_path / "r.h5"), "--no-plot"]) == 2
    err = capsys.readouterr().err
    assert f"atom {edit.ids[1]} is at the position of atom {edit.ids[0]}" in err, err
    assert not (tmp_path / "r.h5").exists()


def test_the_unchanged_data_scene_is_accepted(tmp_path, capsys, granular_data):
    assert main(["check", str(data_scene(tmp_path, granular_data, lambda lines: lines))]) == 0, \
        capsys.readouterr().err


def test_a_table_of_1e308_says_so_without_numpy_s_overflow_warning(tmp_path, capsys):
    import warnings

    from test_bad_scenes import G3, G3_LOAD, TABLE, write_scene

    path = write_scene(tmp_path, G3, [(G3_LOAD, TABLE)], {"t.F": "1e308 0 0 0 1e308 0 0 0 1e308\n"})
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a leaked RuntimeWarning fails the test
        assert main(["check", str(path)]) == 2
    assert "give no finite det F" in capsys.readouterr().err
