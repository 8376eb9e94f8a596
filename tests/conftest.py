import pytest

import rvelab


@pytest.fixture
def lmp():
    """A fresh LAMMPS instance with the rvelab plugin, closed after the test."""
    inst = rvelab.lammps_instance()
    yield inst
    inst.close()


@pytest.fixture
def lmp_factory():
    """Make fresh LAMMPS instances (keyword arguments of lammps_instance); all closed after the test."""
    made = []

    def make(**kwargs):
        made.append(rvelab.lammps_instance(**kwargs))
        return made[-1]

    yield make
    for inst in made:
        inst.close()
