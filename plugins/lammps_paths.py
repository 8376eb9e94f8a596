"""Print the include directories and version of the installed lammps wheel for CMake.

Runs in the build environment. Nothing is imported from lammps itself (its
__init__ has side effects); paths come from package metadata.
"""

import importlib.metadata as md
import importlib.util
import pathlib
import re

MONTHS = "Jan Feb Mar Apr May Jun Jul Aug Sep Oct Nov Dec".split()


def main():
    spec = importlib.util.find_spec("lammps")
    if spec is None or not spec.submodule_search_locations:
        raise SystemExit("rvelab build: the 'lammps' package is not installed in the build environment")
    root = pathlib.Path(list(spec.submodule_search_locations)[0])
    include = root / "include" / "lammps"
    if not (include / "fix.h").is_file():
        raise SystemExit(f"rvelab build: LAMMPS headers not found in {include}")
    text = (root / "__init__.py").read_text()
    num = int(re.search(r"__version__\s*=\s*(\d{8})", text).group(1))
    name = f"{num % 100} {MONTHS[num // 100 % 100 - 1]} {num // 10000}"
    mpi_h = [f for f in md.files("mpich") if str(f).endswith("include/mpi.h")]
    if not mpi_h:
        raise SystemExit("rvelab build: mpi.h of the mpich wheel not found (install lammps[mpi])")
    mpi_include = pathlib.Path(mpi_h[0].locate()).resolve().parent
    print(f"LAMMPS_INCLUDE_DIR={include.resolve()}")
    print(f"MPI_INCLUDE_DIR={mpi_include}")
    print(f"LAMMPS_VERSION_NUM={num}")
    print(f"LAMMPS_VERSION={name}")
    print(f"LAMMPS_WHEEL_VERSION={md.version('lammps')}")


if __name__ == "__main__":
    main()
