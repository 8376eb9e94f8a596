"""Frame surfaces: face triangulations, area vectors (thesis 4.47-4.48) and enclosed volume."""

import numpy as np
import pytest

from rvelab.builders.surface import (
    area_vectors,
    cell_surface,
    check_closed,
    enclosed_volume,
    star_polygon,
    triangulate_face,
)
from rvelab.errors import SetupError


def grid_cell_points(n, dim, jitter=0.0):
    """Cell coordinates of an (n+1)^dim grid's surface points, moved within their faces.

    The move of a coordinate depends only on the point's coordinates inside (0, 1), so
    opposite faces stay exact translates (a periodic frame).
    """
    g = np.stack(np.meshgrid(*[np.linspace(0, 1, n + 1)] * dim, indexing="ij"), -1).reshape(-1, dim)
    g = g[np.any((g == 0) | (g == 1), axis=1)]
    inner = (g > 0) & (g < 1)
    w = np.where(inner, g, 0.0) @ (np.arange(dim) + 1.0)
    shift = 0.4 / n * np.sin(17 * g + 5 * w[:, None])
    return np.where(inner, g + jitter * shift, g)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("jitter", [0.0, 1.0])
def test_parallelepiped_identities(dim, jitter):
    cell = np.array([[3.0, 0.0, 0.0], [0.7, 2.0, 0.0], [-0.4, 0.3, 2.5]])[:dim, :dim]
    t = grid_cell_points(6, dim, jitter)
    facets = cell_surface(t, dim)
    x = t @ cell
    vol = abs(np.linalg.det(cell))
    a = area_vectors(x, facets)
    assert np.abs(a.sum(axis=0)).max() < 1e-12 * vol
    assert np.trace(x.T @ a[:, :dim]) / dim == pytest.approx(vol, rel=1e-12)
    np.testing.assert_allclose(x.T @ a[:, :dim], vol * np.eye(dim), atol=1e-12 * vol)
    assert enclosed_volume(x, facets, dim) == pytest.approx(vol, rel=1e-12)
    # every point is a vertex; a face point not on an edge has an area vector along its face normal
    assert len(np.unique(facets)) == len(t)


def test_curved_faces_keep_the_volume_of_a_periodic_cell():
    """Points displaced normal to their face, the same on opposite faces: volume stays det(P)."""
    t = grid_cell_points(5, 3, jitter=1.0)
    x = t * 4.0
    for a in range(3):
        # a normal displacement that depends only on the in-face coordinates -> identical on +/- faces
        on = (t[:, a] == 0) | (t[:, a] == 1)
        key = np.delete(t[on], a, axis=1)
        x[on, a] += 0.3 * np.sin(7 * key[:, 0] + 3 * key[:, 1]) * np.all((key > 0) & (key < 1), axis=1)
    facets = cell_surface(t, 3)
    assert enclosed_volume(x, facets, 3) == pytest.approx(64.0, rel=1e-12)
    a = area_vectors(x, facets)
    assert np.trace(x.T @ a) / 3 == pytest.approx(64.0, rel=1e-12)


def test_triangulation_keeps_points_on_the_face_boundary():
    uv = np.array([[0, 0], [0.5, 0], [1, 0], [1, 0.5], [1, 1], [0.5, 1], [0, 1], [0, 0.5], [0.5, 0.5]])
    tri = triangulate_face(uv)
    assert len(tri) == 8
    assert set(np.unique(tri)) == set(range(9))


def test_star_polygon_of_a_circle_is_counter_clockwise():
    ang = np.linspace(0, 2 * np.pi, 40, endpoint=False)[::-1]  # given clockwise
    p = np.column_stack([np.cos(ang), np.sin(ang)])
    seg = star_polygon(p, (0, 0))
    area = enclosed_volume(p, seg, 2)
    assert area == pytest.approx(20 * np.sin(2 * np.pi / 40), rel=1e-12)


def test_open_surface_is_refused():
    t = grid_cell_points(2, 3)
    facets = cell_surface(t, 3)
    with pytest.raises(SetupError, match="open edges"):
        check_closed(facets[1:], 3)
    with pytest.raises(SetupError, match="cell corners"):
        cell_surface(t[np.any((t > 0) & (t < 1), axis=1)], 3)
