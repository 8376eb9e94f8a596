"""Where the compiled LAMMPS plugin lives, and what it was built for.

:func:`plugin_dir` is the ``lammps.plugins`` entry point: the ``lammps``
package calls it on import and prepends the directory to
``LAMMPS_PLUGIN_PATH``, from which LAMMPS auto-loads every ``*plugin.so``.
This module must stay free of heavy imports (it runs inside ``import lammps``).
"""

import json
from pathlib import Path

_DIR = Path(__file__).resolve().parent / "plugins"
PLUGIN_NAME = "rveplugin.so"


def plugin_dir() -> str:
    """Directory holding ``rveplugin.so`` (the ``lammps.plugins`` entry point)."""
    return str(_DIR)


def plugin_path() -> Path:
    """Path of the plugin shared object; raises if the build did not install it."""
    path = _DIR / PLUGIN_NAME
    if not path.is_file():
        from rvelab.errors import SetupError

        raise SetupError(
            f"rvelab plugin not found at {path}: install rvelab with 'pip install .' "
            "(it compiles the plugin) rather than putting src/ on the path"
        )
    return path


def build_info() -> dict:
    """LAMMPS version and fix styles the plugin was compiled for."""
    return json.loads((_DIR / "build_info.json").read_text())
