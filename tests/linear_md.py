"""MD of an LJ sphere cube under rve/linear with a ramped F, shared by the parallel and
restart tests. Run as a script under mpiexec:

    mpiexec -n 2 python linear_md.py OUT.json WORKDIR
"""

import json
import sys
from pathlib import Path


sys.path.insert(0, str(Path(__file__).resolve().parent))

import rvelab  # noqa: E402
from rvelab.outputs import fix_vector  # noqa: E402
from systems import lj_cube, surface_frame  # noqa: E402

CHUNK, NCHUNK = 100, 4


def fixes(lmp, frame):
    lmp.commands_string(f"""
        variable f11 equal 1.0-0.02*step/{CHUNK * NCHUNK}
        variable f12 equal 0.01*step/{CHUNK * NCHUNK}
        fix D all rve/linear frame {frame} F v_f11 v_f12 0 0 1 0 0 0 1 penalty 80 4 inertia yes
        fix_modify D energy yes
        fix nve all nve/sphere
        neighbor 0.3 bin
        neigh_modify every 1 delay 0 check yes
    """)


def setup(lmp, workdir):
    lj_cube(lmp, cells=3, style="sphere")
    frame = Path(workdir) / "rve.frame"
    surface_frame(lmp, frame)
    lmp.commands_string("""
        velocity all create 0.3 8812 loop geom
        # by position, not by id: create_atoms numbers atoms differently on 1 and 2 ranks
        variable wx atom 2.0*sin(7.0*x+3.0*y)
        variable wy atom 2.0*cos(3.0*y-2.0*z)
        variable wz atom 2.0*sin(5.0*z+x+1.0)
        set group all omega v_wx v_wy v_wz
    """)
    fixes(lmp, frame)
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


def main(out, workdir):
    lmp = rvelab.lammps_instance()
    setup(lmp, workdir)
    rows = run_chunks(lmp, NCHUNK)
    if lmp.extract_setting("world_rank") == 0:
        Path(out).write_text(json.dumps({"ranks": lmp.extract_setting("world_size"), "rows": rows}))
    lmp.close()


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
