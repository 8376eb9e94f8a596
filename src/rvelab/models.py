"""LAMMPS commands for the interactions of a scene: granular contacts or an atomic potential.

Contacts (``[contact]``) map onto ``pair_style granular``:

* ``hertz`` (3D) with ``youngs_modulus`` E and ``poisson`` nu:
  ``hertz/material E damping nu``, Mindlin tangential stiffness from them
  (``mindlin NULL``), ``damping tsuji`` (a restitution-like ``normal_damping``);
* ``hertz`` (3D) with ``normal_stiffness`` c_p and ``tangential_stiffness`` c_t
  instead: the thesis's law (Box 8, 5.1, 5.3-5.4), read as Hertz's, P = c_p eps^(3/2)
  in the overlap eps for a pair of the mean radius (doc/contact_laws.md says why
  not the literal derivative of (5.1), (9/4) c_p eps^(1/2)). LAMMPS's ``hertz k_n``
  gives F = k_n sqrt(R_eff) eps^(3/2) with R_eff = r_i r_j / (r_i + r_j); with
  k_n = c_p / sqrt(R_m), R_m = r_mean / 2, every pair gets
  P = c_p sqrt(R_eff / R_m) eps^(3/2): the thesis's force for the mean pair, Hertz's
  dependence on the curvature for the others (0.87-1.11 c_p eps^(3/2) over the
  radii 37-60.5 of Box 7). Contact damping (5.3-5.4) with ``contact_damping``
  alpha_c: ``damping velocity`` with eta_n = alpha_c c_p, P_v = alpha_c c_p d(eps)/dt,
  and ``linear_history`` with x_gamma = c_t / c_p, T_v = alpha_c c_t d(gamma)/dt.
  Hardening (h of 4.21) has no LAMMPS tangential model; the thesis's spheres have
  h = 0 (Box 8);
* ``hooke`` (2D): ``hooke k_n eta_n`` with ``normal_stiffness`` k_n, tangential
  ``linear_history k_t x_gamma,t mu`` with ``tangential_stiffness`` k_t;
* Coulomb friction mu = tan(``friction_angle``) in both;
* ``ellipse`` (2D elliptical grains, :mod:`rvelab.particle_kinds`): the plugin's
  ``pair_style rve/ellipse`` with the thesis's law as written (4.15-4.31, 5.1-5.4):
  ``normal_stiffness`` c_p, ``tangential_stiffness`` c_t, ``friction_angle``,
  ``hardening`` h and ``contact_damping`` alpha_c, the penetration measure
  ``measure`` = "area" (the thesis's a^c / l^c) or "depth".

The thesis's 3D spheres (Box 8-9) have c_p = c_t = 1.4e7, a friction angle of 25
degrees (mu = 0.466), no hardening and alpha_c = 0.01. Its 2D grains (Boxes 3 and
5: c_p = c_t = 1e8, h = 1e4, friction angle 30 or 20 degrees, alpha_c = 0.001 or
0.01) take ``ellipse``, which has the hardening and the damping as written (discs
too, written as ellipses with a = b and ``measure = "depth"``).
"""

import math
from pathlib import Path

from rvelab.errors import SetupError

GRANULAR_PAIR_STYLE = "pair_style granular"
#: the OPT variant of eam/alloy: the same sums (energy, forces and virial equal to round-off, 1e-15
#: relative), 1.38x faster per atom step on the Sutton-Chen Cu table (benchmarks/eam_speed.py)
EAM_PAIR_STYLE = "pair_style eam/alloy/opt"
ELLIPSE_PAIR_STYLE = "pair_style rve/ellipse"


def contact_commands(contact, scene_path="<scene>", mean_radius=None):
    """``pair_style``/``pair_coeff`` lines for a ``[contact]`` section.

    ``mean_radius`` is needed for the thesis's Hertz constant (``normal_stiffness``
    with ``model = "hertz"``).
    """
    if contact["model"] == "ellipse":
        return ellipse_contact_commands(contact, scene_path)
    mu = math.tan(math.radians(contact["friction_angle"]))
    damp = float(contact["normal_damping"])
    if contact["model"] == "hertz" and contact["normal_stiffness"] > 0:
        if contact["youngs_modulus"]:
            raise SetupError(f"scene {scene_path}: [contact] hertz takes either youngs_modulus (LAMMPS "
                             f"hertz/material) or normal_stiffness c_p (the thesis's law), not both")
        if not (contact["tangential_stiffness"] > 0 and mean_radius and mean_radius > 0):
            raise SetupError(f"scene {scene_path}: [contact] hertz with normal_stiffness c_p needs "
                             f"tangential_stiffness c_t > 0 (got {contact['tangential_stiffness']})")
        cp, ct, alpha_c = contact["normal_stiffness"], contact["tangential_stiffness"], contact["contact_damping"]
        kn = cp / math.sqrt(0.5 * mean_radius)
        coeff = (f"hertz {kn!r} {float(alpha_c * cp)!r} tangential linear_history {float(ct)!r} "
                 f"{float(ct / cp)!r} {mu!r} damping velocity")
    elif contact["model"] == "hertz":
        e, nu = contact["youngs_modulus"], contact["poisson"]
        if not (e > 0 and 0 <= nu < 0.5):
            raise SetupError(f"scene {scene_path}: [contact] hertz needs youngs_modulus > 0 and "
                             f"0 <= poisson < 0.5, got {e} and {nu}")
        coeff = (f"hertz/material {float(e)!r} {damp!r} {float(nu)!r} tangential mindlin NULL "
                 f"{float(contact['tangential_damping'])!r} {mu!r} damping tsuji")
    else:
        kn, kt = contact["normal_stiffness"], contact["tangential_stiffness"]
        if not (kn > 0 and kt > 0):
            raise SetupError(f"scene {scene_path}: [contact] hooke needs normal_stiffness and "
                             f"tangential_stiffness > 0, got {kn} and {kt}")
        coeff = (f"hooke {float(kn)!r} {damp!r} tangential linear_history {float(kt)!r} "
                 f"{float(contact['tangential_damping'])!r} {mu!r}")
    return [GRANULAR_PAIR_STYLE, f"pair_coeff * * {coeff}", "comm_modify vel yes"]


def ellipse_contact_commands(contact, scene_path="<scene>"):
    """``pair_style rve/ellipse`` lines for a ``[contact]`` section with ``model = "ellipse"``."""
    cp, ct = contact["normal_stiffness"], contact["tangential_stiffness"]
    h, alpha_c = contact["hardening"], contact["contact_damping"]
    if not (cp > 0 and ct >= 0 and h >= 0 and alpha_c >= 0):
        raise SetupError(f"scene {scene_path}: [contact] ellipse needs normal_stiffness > 0 and "
                         f"tangential_stiffness, hardening, contact_damping >= 0, got {cp}, {ct}, {h}, {alpha_c}")
    if contact["measure"] not in ("area", "depth"):
        raise SetupError(f"scene {scene_path}: [contact] measure must be 'area' or 'depth', got "
                         f"{contact['measure']!r}")
    coeff = " ".join(repr(float(v)) for v in (cp, ct, contact["friction_angle"], h, alpha_c))
    return [ELLIPSE_PAIR_STYLE, f"pair_coeff * * {coeff} measure {contact['measure']}", "comm_modify vel yes"]


def granular_restart_fixup(kind):
    """Lines after ``read_restart`` of a granular RVE of particle ``kind`` ("sphere" or "ellipse").

    Ellipses get their semi-axes back (:func:`rvelab.particle_kinds.after_restart_commands`);
    ``pair_style rve/ellipse`` and its contact history come back from the file
    as they are. Discs and spheres: see :func:`granular_restart_commands`.
    """
    from rvelab.particle_kinds import after_restart_commands

    if kind == "ellipse":
        return after_restart_commands(kind) + ["comm_modify vel yes"]
    return granular_restart_commands(None)[1:]


def granular_restart_commands(restart_file):
    """Commands that continue a granular RVE from a LAMMPS restart file.

    The restart file brings back the pair style, its coefficients and the
    contact history; re-specifying them would drop the history. The pair style
    line alone is given again: for an unchanged style LAMMPS re-reads only its
    settings (coefficients and history stay), and the settings are the only
    place where pair granular sets its global cutoff. read_restart leaves that
    cutoff uninitialised (LAMMPS 22 Jul 2025, PairGranular), so without this
    the neighbour cutoff comes out at random: 0 (contacts across bins missed,
    RVEs come apart), huge (LAMMPS stops on "box size << cutoff") or another
    bin size (round-off differences between runs of the same file).
    """
    return [f"read_restart {restart_file}", GRANULAR_PAIR_STYLE, "comm_modify vel yes"]


def potential_commands(potential, scene_path="<scene>", threads=1):
    """``pair_style``/``pair_coeff`` lines for a ``[potential]`` section (``threads`` > 1: the plain EAM style,
    which LAMMPS's ``-sf omp`` turns into its OpenMP variant; the OPT one has none)."""
    style = potential["style"]
    eam = EAM_PAIR_STYLE if threads <= 1 else "pair_style eam/alloy"
    if style == "eam/alloy" and potential.get("analytic"):
        from rvelab.potentials.tables import analytic_table

        path, form = analytic_table(potential["analytic"], potential.get("parameters", ""),
                                    potential.get("cutoff"), where=f"scene {scene_path}: [potential]")
        elements = " ".join(potential.get("elements") or [form.symbol])
        return [eam, f"pair_coeff * * {path} {elements}"]
    if style == "eam/alloy":
        from rvelab.engine import potentials_dir

        path = Path(potential["file"])
        if not path.is_absolute() and not path.exists():
            path = Path(potentials_dir()) / path
        if not path.is_file():
            raise SetupError(f"scene {scene_path}: [potential] file {potential['file']} not found "
                             f"(looked in the working directory and {potentials_dir()})")
        elements = " ".join(potential["elements"])
        if not elements:
            raise SetupError(f"scene {scene_path}: [potential] eam/alloy needs 'elements'")
        return [eam, f"pair_coeff * * {path} {elements}"]
    coeffs = [float(c) for c in potential["coeffs"]]
    need = {"morse": 3, "lj/cut": 2}[style]
    if len(coeffs) != need or not potential["cutoff"] > 0:
        raise SetupError(f"scene {scene_path}: [potential] {style} needs coeffs ({need} numbers) and a "
                         f"cutoff > 0, got coeffs {potential['coeffs']} cutoff {potential['cutoff']}")
    return [f"pair_style {style} {float(potential['cutoff'])!r}",
            "pair_coeff 1 1 " + " ".join(repr(c) for c in coeffs)]
