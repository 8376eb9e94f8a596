"""The macro results of an FE² run as an XDMF time series (meshio), for ParaView.

One time per load step (the time value is the load step): the displacement
at the mesh vertices (ParaView's "Warp By Vector" draws the deformed mesh),
and per element the means over its sampling points of F̄, σ̄ and P̄ (tensors
of 9 components), det F̄, the rotation angle of R̄ = F̄ Ū⁻¹ in degrees (as
the plot), the equivalent shear strain γ = sqrt(2 dev E : dev E) of the
Green-Lagrange strain E = (F̄ᵀF̄ − 1)/2 (the shear band shows as its
ridge), and the largest count of particles outside an RVE's frame box.
The cells are the mesh's triangles with straight edges: a P2 run's
midside displacements are not drawn.
"""

import contextlib
from pathlib import Path

import h5py
import numpy as np

from rvelab.errors import SetupError
from rvelab.extras import require
from rvelab.fe2.measures import rotation_angle
from rvelab.fe2.step_record import GROUP


def shear_strain(F):
    """Equivalent shear strain sqrt(2 dev E : dev E) of the in-plane Green-Lagrange strain, F (..., 3, 3)."""
    F2 = np.asarray(F)[..., :2, :2]
    E = 0.5 * (np.einsum("...ki,...kj->...ij", F2, F2) - np.eye(2))
    dev = E - 0.5 * np.trace(E, axis1=-2, axis2=-1)[..., None, None] * np.eye(2)
    return np.sqrt(2.0 * np.einsum("...ij,...ij->...", dev, dev))


def element_means(values, nelems):
    """Means over each element's sampling points of per-point ``values`` (npoints, ...)."""
    v = np.asarray(values)
    return v.reshape((nelems, -1) + v.shape[1:]).mean(axis=1)


def write_xdmf(result, out=None):
    """Write the XDMF time series of the FE² result file ``result``; returns its path (default
    ``<result>-macro.xdmf``; its data go to the ``.h5`` of the same name beside it)."""
    meshio = require("meshio", "the FE² XDMF export", "fe2")
    result = Path(result).resolve()
    out = Path(out).resolve() if out else result.with_name(result.stem + "-macro.xdmf")
    if out.suffix != ".xdmf":
        raise SetupError(f"rvelab export: the output must be an .xdmf file, got {out}")
    with h5py.File(result, "r") as h5:
        if h5.attrs.get("kind", "") != "fe2" or GROUP not in h5:
            raise SetupError(f"rvelab export: {result} is not an FE² result file (kind "
                             f"{h5.attrs.get('kind', '')!r}); only FE² runs have a macro mesh to export")
        g = h5[GROUP]
        data = {k: g[k][()] for k in ("F", "sigma", "P", "d", "rve_outside")}
        verts, tris = h5["mesh/vertices"][()], h5["mesh/triangles"][()].astype(int)
    nv, ne = len(verts), len(tris)
    points = np.zeros((nv, 3))
    points[:, :2] = verts
    data_file = out.with_suffix(".h5")
    if data_file == result:
        raise SetupError(f"rvelab export: {out} would write its data over the result file {result}; "
                         f"choose another name")
    # meshio's writer puts the .h5 into the working directory: write from the XDMF's own
    with contextlib.chdir(out.parent.resolve()), meshio.xdmf.TimeSeriesWriter(out.name) as writer:
        writer.write_points_cells(points, [("triangle", tris)])
        for k in range(len(data["F"])):
            d = data["d"][k]
            u = np.zeros((nv, 3))
            u[:, 0], u[:, 1] = d[0:2 * nv:2], d[1:2 * nv:2]
            F = data["F"][k]
            cells = {
                "F": element_means(F, ne).reshape(ne, 9),
                "sigma": element_means(data["sigma"][k], ne).reshape(ne, 9),
                "P": element_means(data["P"][k], ne).reshape(ne, 9),
                "det_F": element_means(np.linalg.det(F), ne),
                "rotation_deg": element_means(np.degrees(rotation_angle(F)), ne),
                "shear_strain": element_means(shear_strain(F), ne),
                "rve_outside": np.asarray(data["rve_outside"][k], dtype=float).reshape(ne, -1).max(axis=1),
            }
            writer.write_data(float(k), point_data={"displacement": u},
                              cell_data={name: [value] for name, value in cells.items()})
    return out
