"""The native-LAMMPS peer: a periodic fcc box, relaxed and strained with change_box.

The box is created by LAMMPS itself (``lattice fcc``, ``create_atoms``), its
lattice constant relaxed with ``fix box/relax iso 0``, and each strain applied
with ``change_box ... remap`` (a triclinic box for shear); the stress is
``compute pressure NULL virial`` converted by :func:`rvelab.outputs.stress_from_pressure`.
fcc needs no internal relaxation under homogeneous strain (every atom is a
centre of inversion); the force norm after each strain is checked anyway.
"""

from rvelab.engine import OwnsLammps, commands, lammps_instance
from rvelab.errors import ConvergenceError
from rvelab.outputs import stress_from_pressure


class PeriodicBox(OwnsLammps):
    """``cells``^3 fcc unit cells of ``material`` in a periodic LAMMPS box (metal units)."""

    def __init__(self, material, cells=4, a=None):
        self.material, self.cells = material, int(cells)
        self.lmp = lammps_instance()
        commands(self.lmp, f"""
            units metal
            atom_style atomic
            boundary p p p
            lattice fcc {float(material.a0 if a is None else a)!r}
            region box prism 0 {cells} 0 {cells} 0 {cells} 0 0 0
            create_box 1 box
            create_atoms 1 box
            mass 1 {material.mass!r}
            {material.pair_commands()}
            neighbor 1.0 bin
            compute W all pressure NULL virial
            thermo_style custom step pe fnorm lx ly lz xy xz yz c_W[1]
            thermo_modify norm no
        """, where="periodic box")

    def relax_lattice(self):
        """Relax the lattice constant at zero pressure (box/relax iso); returns a0 in Å."""
        commands(self.lmp, """
            fix R all box/relax iso 0.0 vmax 0.001
            min_modify line quadratic
            minimize 0 1e-14 1000 10000
            unfix R
            run 0 post no
        """, where="periodic box lattice relaxation")
        return self.lx / self.cells

    @property
    def lx(self):
        return float(self.lmp.get_thermo("lx"))

    def stress(self):
        """(3, 3) Cauchy stress, eV/Å^3, tension positive, of the current box."""
        commands(self.lmp, "run 0 post no", where="periodic box")
        fnorm = float(self.lmp.get_thermo("fnorm"))
        if fnorm > 1e-8:
            raise ConvergenceError("periodic box: atoms not in equilibrium after the strain "
                                   f"(force norm {fnorm:.2e} eV/Å)")
        return stress_from_pressure(self.lmp, [self.lmp.extract_compute("W", 0, 1)[i] for i in range(6)])

    def strained_stress(self, component, strain):
        """Stress of the box under ``strain`` of ``component`` ("xx" or "xy"), restored afterwards.

        "xx": F = I + strain e1 (x) e1 (``change_box x final``); "xy": simple shear
        F = I + strain e1 (x) e2 (tilt xy = strain * ly).
        """
        lx = self.lx
        ly = float(self.lmp.get_thermo("ly"))
        xy0 = float(self.lmp.get_thermo("xy"))
        if component == "xx":
            apply, undo = f"change_box all x final 0 {lx * (1 + strain)!r} remap units box", \
                f"change_box all x final 0 {lx!r} remap units box"
        elif component == "xy":
            apply, undo = f"change_box all xy final {xy0 + strain * ly!r} remap units box", \
                f"change_box all xy final {xy0!r} remap units box"
        else:
            raise ValueError(f"strained_stress: component must be 'xx' or 'xy', got {component!r}")
        commands(self.lmp, apply, where="periodic box strain")
        s = self.stress()
        commands(self.lmp, undo, where="periodic box strain")
        return s

    def elastic_constants(self, strain):
        """C11, C12, C44 (eV/Å^3) from central differences at +-strain."""
        sp, sm = self.strained_stress("xx", strain), self.strained_stress("xx", -strain)
        c11 = (sp[0, 0] - sm[0, 0]) / (2 * strain)
        c12 = (sp[1, 1] - sm[1, 1]) / (2 * strain)
        gp, gm = self.strained_stress("xy", strain), self.strained_stress("xy", -strain)
        c44 = (gp[0, 1] - gm[0, 1]) / (2 * strain)
        return float(c11), float(c12), float(c44)
