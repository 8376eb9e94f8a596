"""MD of an LJ sphere cube under an rve fix (D, P or S) with a ramped F, shared by the
parallel and restart tests. Run as a script under mpiexec:

    mpiexec -n 2 python rve_md.py KIND OUT.json WORKDIR [ENFORCE]

ENFORCE is penalty (default) or exact.
"""

import json
import sys
from pathlib import Path


sys.path.insert(0, str(Path(__file__).resolve().parent))

import rvelab  # noqa: E402
from rvelab.outputs import fix_vector  # noqa: E402
from systems import fcc_box_frame, lj_cube  # noqa: E402

CHUNK, NCHUNK = 100, 4
LJ_FCC_A = (4 / 0.9) ** (1 / 3)
FIXES = {"D": "rve/linear", "P": "rve/periodic", "S": "rve/traction"}
PENALTY = {"D": "80 4", "P": "80 4", "S": "10"}


def fixes(lmp, frame, kind, enforce="penalty"):
    how = f"penalty {PENALTY[kind]}" if enforce == "penalty" else "enforce exact"
    lmp.commands_string(f"""
        variable f11 equal 1.0-0.02*step/{CHUNK * NCHUNK}
        variable f12 equal 0.01*step/{CHUNK * NCHUNK}
        fix D all {FIXES[kind]} frame {frame} F v_f11 v_f12 0 0 1 0 0 0 1 {how} inertia yes
        fix_modify D energy yes
        fix nve all nve/sphere
        neighbor 0.3 bin
        neigh_modify every 1 delay 0 check yes
    """)


def setup(lmp, workdir, kind, enforce="penalty"):
    lj_cube(lmp, cells=3, style="sphere")
    frame = Path(workdir) / "rve.frame"
    fcc_box_frame(lmp, frame, LJ_FCC_A)
    lmp.commands_string("""
        velocity all create 0.3 8812 loop geom
        # by position, not by id: create_atoms numbers atoms differently on 1 and 2 ranks
        variable wx atom 2.0*sin(7.0*x+3.0*y)
        variable wy atom 2.0*cos(3.0*y-2.0*z)
        variable wz atom 2.0*sin(5.0*z+x+1.0)
        set group all omega v_wx v_wy v_wz
    """)
    fixes(lmp, frame, kind, enforce)
    return frame


def record(lmp):
    return {"step": lmp.extract_global("ntimestep"), "rve": fix_vector(lmp, "D").tolist(),
            "etotal": lmp.get_thermo("etotal")}


def run_chunks(lmp, n):
    rows = []
    for _ in range(n):
        lmp.command(f"run {CHUNK} post no")
        rows.append(record(lmp))
    return rows


def write_rows(lmp, rows, out):
    """The rows and the rank count as JSON (rank 0)."""
    if lmp.extract_setting("world_rank") == 0:
        Path(out).write_text(json.dumps({"ranks": lmp.extract_setting("world_size"), "rows": rows}))


def main(kind, out, workdir, enforce="penalty"):
    lmp = rvelab.lammps_instance()
    setup(lmp, workdir, kind, enforce)
    write_rows(lmp, run_chunks(lmp, NCHUNK), out)
    lmp.close()


if __name__ == "__main__":
    main(*sys.argv[1:5])
