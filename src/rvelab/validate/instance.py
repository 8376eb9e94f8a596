"""Objects that own one LAMMPS instance and close it on exit."""


class OwnsLammps:
    """Mixin: ``self.lmp`` is closed by :meth:`close` or at the end of a ``with`` block."""

    lmp = None

    def close(self):
        if self.lmp is not None:
            self.lmp.close()
            self.lmp = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
