"""The thesis's examples of chapters 5, 6 (FE²) and 10: scene, quick variant, figures and the relations the report checks.

Each :class:`Example` names a scene of ``rvelab/scenes/thesis/`` with the
thesis's data and its ``-quick`` variant for CI. :class:`Panel` is one diagram
of a thesis figure, in the thesis's axes and signs. ``relations`` name the
checks of :mod:`rvelab.thesis.relations` that apply; :data:`COMPARISONS` are
the thesis's statements about two examples (the larger circular RVE is
stiffer, ...). ``minutes``: the full run's wall time on this project's 2-core
machines (all constraints, seed 1, one process, with other jobs sharing the
cores: an upper bound), as ``rvelab thesis list`` shows it.
"""

from dataclasses import dataclass
from importlib.resources import files


@dataclass(frozen=True)
class Panel:
    """One diagram: ``sign`` sigma_ij against the compression (``x = "compression"``: -Delta F_kk, over the
    compression steps) or the shear component of F (``x = "shear"``, over the shear steps)."""

    figure: str
    i: int
    j: int
    sign: float
    x: str


@dataclass(frozen=True)
class Example:
    name: str
    section: str
    title: str
    figures: str
    panels: tuple = ()
    relations: tuple = ()
    quick: bool = True
    minutes: float | None = None
    variant_of: str | None = None
    states: tuple = ()  # MD: the driven F component at the thesis's structure figures (site energies, ...)
    kind: str = "rve"  # "rve": an RVE along a load path (chapters 5, 10); "fe2": an FE² run (chapter 6)

    def scene_file(self, quick=False):
        """The scene (or its quick variant) as a path."""
        return files("rvelab") / "scenes" / "thesis" / (f"{self.name}-quick.toml" if quick else f"{self.name}.toml")


RVE_2D = ("counts", "bound_order", "at_rest", "equilibrium", "dilatancy", "coordination")
PANELS_2D = (Panel("35a", 0, 0, -1.0, "compression"), Panel("35b", 0, 1, 1.0, "shear"),
             Panel("36a", 0, 0, -1.0, "shear"), Panel("36b", 1, 1, -1.0, "shear"))
PANELS_3D = (Panel("a", 0, 0, -1.0, "compression"), Panel("b", 0, 0, -1.0, "shear"),
             Panel("c", 0, 2, 1.0, "shear"), Panel("d", 2, 2, -1.0, "shear"))


def _panels(prefix, panels):
    return tuple(Panel(f"{prefix}{p.figure}", p.i, p.j, p.sign, p.x) for p in panels)


EXAMPLES = (
    Example("ellipses-256", "5.3.1", "rectangular periodic RVE of 256 ellipses, path 5.7", "Figs. 34-38",
            PANELS_2D, RVE_2D, minutes=10.6),
    Example("discs-256", "5.3.1", "its disc variant (Fig. 34's caption says discs)", "Figs. 34-38",
            PANELS_2D, RVE_2D, quick=False, variant_of="ellipses-256", minutes=2.0),
    Example("ellipses-256-sawtooth", "5.3.2", "the 256-ellipse RVE under cyclic shear", "Fig. 40",
            (Panel("40a", 0, 1, 1.0, "shear"), Panel("40b", 1, 1, 1.0, "shear")),
            ("bound_order", "at_rest", "residual_shear"), minutes=2.8),
    Example("ellipses-305-circle", "5.3.3", "circular RVE of 305 ellipses, D and S", "Figs. 41-43",
            (Panel("42a", 1, 1, -1.0, "compression"), Panel("42b", 0, 1, 1.0, "shear"),
             Panel("43a", 0, 0, -1.0, "shear"), Panel("43b", 1, 1, -1.0, "shear")), RVE_2D, minutes=2.1),
    Example("ellipses-161-circle", "5.3.3", "circular RVE of 161 ellipses, D and S", "Figs. 42-43",
            (Panel("42a", 1, 1, -1.0, "compression"), Panel("42b", 0, 1, 1.0, "shear"),
             Panel("43a", 0, 0, -1.0, "shear"), Panel("43b", 1, 1, -1.0, "shear")), RVE_2D, minutes=1.0),
    Example("ellipses-187-wavy", "5.3.4", "periodic RVE of 187 grains with wavy sides", "Figs. 44-47",
            (Panel("45a", 0, 0, -1.0, "compression"), Panel("45b", 0, 1, 1.0, "shear"),
             Panel("46a", 0, 0, -1.0, "shear"), Panel("46b", 1, 1, -1.0, "shear")), RVE_2D, minutes=1.9),
    Example("discs-187-wavy", "5.3.4", "its disc variant (Fig. 44's caption says circular granules)",
            "Figs. 44-47", (Panel("45a", 0, 0, -1.0, "compression"), Panel("45b", 0, 1, 1.0, "shear")),
            RVE_2D, quick=False, variant_of="ellipses-187-wavy", minutes=1.7),
    Example("spheres-513", "5.4.1", "cubic periodic RVE of 513 spheres, path 5.9", "Figs. 48b, 49, 52-55",
            _panels("54", PANELS_3D), RVE_2D + ("jamming",), minutes=4.4),
    Example("spheres-4076", "5.4.1", "cubic periodic RVE of 4076 spheres, path 5.9", "Figs. 48a, 50, 51, 53, 55",
            _panels("51", PANELS_3D), RVE_2D + ("jamming",), minutes=41.0),
)

FE2_SQUARE = ("fe2_peak", "fe2_drop", "fe2_effort", "fe2_equilibrium", "fe2_contacts", "fe2_unjammed")
FE2_BIAXIAL = ("fe2_friction_angle", "fe2_band", "fe2_effort", "fe2_equilibrium", "fe2_contacts", "fe2_unjammed")
EXAMPLES += (
    Example("6.3.1-square", "6.3.1", "FE² square specimen, l = 25, 150 RVEs of 219 discs, sigma_0 = 1e5 (text)",
            "Figs. 58-62", relations=FE2_SQUARE, kind="fe2"),
    Example("6.3.1-square-1e4", "6.3.1", "the same with sigma_0 = 1e4 (Fig. 59)", "Figs. 58-62",
            relations=FE2_SQUARE, kind="fe2", quick=False, variant_of="6.3.1-square"),
    Example("6.3.2-biaxial", "6.3.2", "FE² biaxial test (shf03) quarter, 400 RVEs (401-element reading)",
            "Figs. 63-66", relations=FE2_BIAXIAL, kind="fe2"),
    Example("6.3.2-biaxial-1203", "6.3.2", "the same with three RVEs per element, 1200 RVEs (1203 reading)",
            "Figs. 63-66", relations=FE2_BIAXIAL, kind="fe2", quick=False, variant_of="6.3.2-biaxial"),
)

METALS = ("Al", "Au", "Pb", "Ag", "Cu")  # Table 3
PANELS_81 = (Panel("81a", 0, 2, 1.0, "shear"), Panel("81b", 1, 1, 1.0, "shear"))
EXAMPLES += tuple(
    Example(f"sc-4631-{m}{variant}", "10.1.1", f"fcc {m} cube of 4631 atoms (Sutton-Chen, Table 3), 300 K, F13 to 0.25 "
            + ("with F_ii = 1 - 0.10 as printed" if not variant else "with F_ii = 1 - 0.01 (the printed 0.10 read as "
                                                                  "a misprint)"),
            "Figs. 80-81", PANELS_81, ("bound_order", "elastic_limit"), quick=not variant,
            variant_of=f"sc-4631-{m}" if variant else None, minutes=60.0)  # measured 40-57 beside another run
    for variant in ("", "-slight") for m in METALS)

PANELS_84 = (Panel("84a", 0, 0, 1.0, "shear"), Panel("84b", 1, 1, 1.0, "shear"), Panel("84c", 0, 1, 1.0, "shear"))
EXAMPLES += (
    Example("eam2d-263-defect", "10.2.1", "2D triangular Al lattice with a point defect, Huang EAM, F12 to 0.25",
            "Figs. 83-85", PANELS_84, ("bound_order_driven", "steepens_after", "defect_moves"),
            states=(0.015, 0.085, 0.150), minutes=5.1),
    Example("eam2d-1440-two-defects", "10.2.2", "2D triangular Al lattice with two opposite point defects",
            "Fig. 86", PANELS_84, ("bound_order_driven", "defects_annihilate"), states=(0.01, 0.13, 0.25),
            minutes=18.6),
    Example("sc-34320-void", "10.2.3", "Cu nanovoid (34320 atoms, Sutton-Chen) under S, F13 to 0.25", "Figs. 87-90",
            (Panel("89", 0, 2, 1.0, "shear"),), ("void_yield", "void_partials"), states=(0.0, 0.15, 0.16, 0.17)),
    Example("lj-2910-fracture", "10.2.4", "2D LJ Al lattice with an elliptical void under S, stretched",
            "Figs. 91-94", (Panel("93a", 0, 0, 1.0, "dF11"), Panel("93a", 1, 1, 1.0, "dF11")),
            ("fracture_softening", "crack_forces"), states=(0.0, 0.11, 0.25), minutes=1.6),
)

#: (softer, stiffer, relation): the thesis's statements about two groups of examples
GROUPS = (
    (("sc-4631-Al", "sc-4631-Pb"), ("sc-4631-Ag", "sc-4631-Au", "sc-4631-Cu"), "softer_in_shear"),
    (("sc-4631-Al-slight", "sc-4631-Pb-slight"), ("sc-4631-Ag-slight", "sc-4631-Au-slight", "sc-4631-Cu-slight"),
     "softer_in_shear"),
)

#: (larger, smaller, relation): the thesis's statements about two examples (:mod:`rvelab.thesis.relations`)
COMPARISONS = (
    ("ellipses-305-circle", "ellipses-161-circle", "stiffer_in_compression_larger"),
    ("spheres-4076", "spheres-513", "stiffer_in_compression_smaller"),
    ("spheres-4076", "spheres-513", "narrower_gap_larger"),
    ("spheres-4076", "spheres-513", "coordination_converges"),
)

BY_NAME = {e.name: e for e in EXAMPLES}


def example(name):
    """The example called ``name``; a clear error naming the allowed ones otherwise."""
    from rvelab.errors import SetupError

    if name not in BY_NAME:
        raise SetupError(f"rvelab thesis: unknown example {name!r}; allowed: {', '.join(BY_NAME)} or all")
    return BY_NAME[name]
