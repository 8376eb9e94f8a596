"""Checks shared by the builder tests: frame identities, periodic links, LAMMPS runs."""

import numpy as np
import pytest


def check_frame_identities(rve, rel=1e-10):
    """Sum A_q = 0, (1/d) tr sum X_q (x) A_q = |V| = volume enclosed by the facets, closed surface."""
    from rvelab.builders.surface import check_closed, enclosed_volume

    fr, d = rve.frame, rve.dimension
    vol = fr.rves[0].volume
    x = rve.positions[fr.tags - 1]
    scale = vol ** ((d - 1) / d)
    assert np.abs(fr.area.sum(axis=0)).max() < rel * scale
    assert np.trace(x[:, :d].T @ fr.area[:, :d]) / d == pytest.approx(vol, rel=rel)
    # the full tensor: sum X_q (x) A_q = |V| 1 (G = 0 at F = 1 for the traction constraint)
    np.testing.assert_allclose(x[:, :d].T @ fr.area[:, :d], vol * np.eye(d), rtol=0, atol=rel * vol)
    assert enclosed_volume(rve.positions, fr.facets - 1, d) == pytest.approx(vol, rel=rel)
    check_closed(fr.facets, d)
    assert set(np.unique(fr.facets)) <= set(fr.tags)


def check_links_are_translates(rve, tol=1e-12):
    """X+ - X- is a nonzero lattice vector of the periodic cell (to tol, relative), - to +."""
    fr, d = rve.frame, rve.dimension
    assert len(fr.links)
    cell = rve.cell[:d, :d]
    dx = rve.positions[fr.links[:, 1] - 1, :d] - rve.positions[fr.links[:, 0] - 1, :d]
    m = dx @ np.linalg.inv(cell)
    assert np.abs(m - np.round(m)).max() < tol
    assert np.all(np.abs(np.round(m)).sum(axis=1) >= 1)
    assert np.all(np.round(m) >= 0)
    if rve.radii is not None:
        np.testing.assert_array_equal(rve.radii[fr.links[:, 0] - 1], rve.radii[fr.links[:, 1] - 1])


def run_under_frame_fix(lmp, rve, tmp_path, steps=50, style="rve/linear", options=None):
    """Read an RVE written by the builders and run it a few steps under a frame fix (default D)."""
    rve.write(tmp_path)
    d = rve.dimension
    if rve.radii is not None:
        atoms = "sphere"
        rmin = float(rve.radii.min())
        mmin = 4.0 / 3.0 * np.pi * rmin**3 * rve.density
        kn = 1000.0 * mmin  # normal stiffness: contact period ~ 0.2 time units for the lightest particle
        pair = f"pair_style granular\npair_coeff * * hooke {kn!r} 0.5 tangential linear_nohistory 1.0 0.3"
        integrate = "fix nve all nve/sphere"
        dt = 0.002
        fix_extra = "penalty 50 rotate fixed" if options is None else options
    else:
        atoms = "atomic"
        pair = "pair_style lj/cut 2.5\npair_coeff 1 1 1.0 1.0"
        integrate = "fix nve all nve"
        dt = 0.002
        fix_extra = "penalty 50" if options is None else options
    lmp.commands_string(f"""
        units lj
        dimension {d}
        atom_style {atoms}
        atom_modify map array
        boundary s s {'p' if d == 2 else 's'}
        comm_modify vel yes
        read_data {tmp_path / 'rve.data'}
        {pair}
        velocity all create 0.01 4928 loop geom
        fix D all {style} frame {tmp_path / 'rve.frame'} F 0.995 0.002 0 0 1 0 0 0 1 {fix_extra}
        {integrate}
        {'fix plane all enforce2d' if d == 2 else ''}
        timestep {dt}
        thermo_modify lost error
        run {steps} post no
    """)
    # the fix took the builder's frame as it is: its volume is the builder's |V| mapped by F (under S the
    # volume its surface encloses), and the frame atoms follow the constraint to a small part of a particle
    from rvelab.library import rve_outputs

    o = rve_outputs(lmp, "D")
    F = np.array([[0.995, 0.002, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    expected = np.linalg.det(F[:d, :d]) * rve.volume
    size = float(rve.radii.min()) if rve.radii is not None else 1.0
    if style == "rve/traction":  # the volume the current frame surface encloses (its atoms move a little)
        assert o.volume == pytest.approx(expected, rel=1e-3)
    else:  # det F |V|, with the |V| of the frame file
        assert o.volume == pytest.approx(expected, rel=1e-12)
    assert 0 <= o.residual < 0.1 * size
