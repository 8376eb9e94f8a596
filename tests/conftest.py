import pytest

import rvelab


@pytest.fixture
def lmp():
    """A fresh LAMMPS instance with the rvelab plugin, closed after the test."""
    inst = rvelab.lammps_instance()
    yield inst
    inst.close()
