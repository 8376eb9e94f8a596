"""How rvelab writes a duration: a rough estimate before a run, the time left during it."""


def rough(seconds):
    """An estimate: ``40 s``, ``12 min``, ``3.5 h``, ``12 days``."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    if seconds < 3 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.3g} days"


def minutes_seconds(seconds):
    """A measured time: ``12m05s``."""
    m, s = divmod(int(seconds), 60)
    return f"{m}m{s:02d}s"
