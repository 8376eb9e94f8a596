"""MD of a small 2D ellipse RVE under an rve fix (D, P or S) with a ramped F and frictional
contacts (pair rve/ellipse), shared by the parallel and restart tests of the ellipses (the
chunks and rows of rve_md.py). Run as a script under mpiexec:

    mpiexec -n 2 python ellipse_md.py KIND RVE_DIR OUT.json
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import rvelab  # noqa: E402
from rve_md import CHUNK, NCHUNK, run_chunks, write_rows  # noqa: E402
from rvelab.particle_kinds import read_data_commands  # noqa: E402

FIXES = {"D": "rve/linear", "P": "rve/periodic", "S": "rve/traction"}
# the thesis's law (Box 5) for grains of unit size and density: c_p, c_t, friction angle, h,
# alpha_c, with c_t and the time step such that the stiffest (tangential) contact mode is
# integrated stably (omega dt about 0.2; at c_t = c_p it would be past 2)
LAW = "1e4 1e3 20.0 1.0 0.01 measure area"
TIMESTEP = 0.002


def setup(lmp, rve_dir, kind, enforce="penalty"):
    head, read = read_data_commands("ellipse", Path(rve_dir) / "rve.data")
    lmp.commands_list(["units lj", "dimension 2"] + head + ["boundary s s p"] + read)
    lmp.commands_string(f"""
        pair_style rve/ellipse
        pair_coeff * * {LAW}
        comm_modify vel yes
        neighbor 0.05 bin
        neigh_modify every 1 delay 0 check yes
        timestep {TIMESTEP}
        # by position, not by id, so that 1 and 2 ranks start alike
        variable wz atom 0.3*sin(7.0*x+3.0*y)
        set group all omega 0 0 v_wz
    """)
    fixes(lmp, rve_dir, kind, enforce)


def fixes(lmp, rve_dir, kind, enforce="penalty"):
    lmp.commands_string(f"""
        variable f11 equal 1.0-0.01*step/{CHUNK * NCHUNK}
        variable f12 equal 0.01*step/{CHUNK * NCHUNK}
        fix D all {FIXES[kind]} frame {Path(rve_dir) / 'rve.frame'} F v_f11 v_f12 0 0 v_f11 0 0 0 1 inertia yes enforce {enforce}
        fix_modify D energy yes
        fix R all rve/relax alpha 0.05
        fix 2d all enforce2d
    """)


def main(kind, rve_dir, out):
    lmp = rvelab.lammps_instance()
    setup(lmp, rve_dir, kind)
    write_rows(lmp, run_chunks(lmp, NCHUNK), out)
    lmp.close()


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3])
