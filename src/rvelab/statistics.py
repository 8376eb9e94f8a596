"""Error bars and stationarity of MD time series (pure numpy).

A time series is an array ``samples`` of shape (n, ...): n samples along axis 0,
taken at equal intervals, any trailing shape (a scalar series, (K, 3, 3)
stresses of K RVEs, ...); every trailing component is analysed on its own.

* :func:`block_average` — the mean and its standard error by block averaging
  (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)), the block size chosen
  by the criterion of Lee et al., Phys. Rev. E 83, 066706 (2011), Eq. 14
  (also Wolff, Comput. Phys. Commun. 156, 143 (2004), Eq. 47);
* :func:`blocking` — the whole blocking analysis (standard error against block
  size), for plots and diagnostics;
* :func:`correlation_time` — the integrated autocorrelation time implied by it;
* :func:`drift`, :func:`drift_statistic`, :func:`stationary` — the thesis's
  stationarity condition (9.19), <dA/dt>_time = 0 over the averaging window,
  as a significance test: the change of a fitted straight line across the
  window compared with its own error bar.

See ``doc/sampling.md`` for the assumptions and measured numbers.
"""

from dataclasses import dataclass

import numpy as np

from rvelab.errors import SetupError

__all__ = [
    "Blocking",
    "blocking",
    "block_average",
    "correlation_time",
    "drift",
    "drift_statistic",
    "stationary",
    "MIN_BLOCKS",
    "DRIFT_MIN_BLOCKS",
    "STATIONARY_THRESHOLD",
]

#: fewest blocks an automatic error estimate uses (its own relative error is 1/sqrt(2 (nb - 1)))
MIN_BLOCKS = 4
#: fewest blocks of the drift fit (nb - 2 degrees of freedom)
DRIFT_MIN_BLOCKS = 8
#: |drift| / error bar of the drift below which a series counts as stationary
STATIONARY_THRESHOLD = 3.0


def _series(samples, what, minimum):
    x = np.asarray(samples, dtype=float)
    if x.ndim < 1 or x.shape[0] < minimum:
        raise SetupError(
            f"{what}: need a time series of at least {minimum} samples along axis 0, got shape {x.shape}"
        )
    if not np.all(np.isfinite(x)):
        raise SetupError(f"{what}: the samples contain NaN or inf")
    return x


def _block_means(x, size):
    """Means of the last n // size blocks of ``size`` samples (the first n % size are dropped)."""
    nb = x.shape[0] // size
    return x[x.shape[0] - nb * size :].reshape(nb, size, *x.shape[1:]).mean(axis=1)


def _explicit_blocks(n_blocks, n, minimum, what):
    if isinstance(n_blocks, bool) or int(n_blocks) != n_blocks or not minimum <= n_blocks <= n:
        raise SetupError(
            f"{what}: n_blocks must be an integer from {minimum} to the number of samples {n}, got {n_blocks}"
        )
    return int(n_blocks)


def _pick(levels, per_level):
    """per_level (L, ...) at each component's level (...)."""
    return np.take_along_axis(per_level, levels[None, ...], axis=0)[0]


@dataclass
class Blocking:
    """Blocking analysis of a time series of n samples.

    Attributes
    ----------
    n : int
        Number of samples.
    block_size : (L,) int array
        Samples per block at each level: 1, 2, 4, ... (while at least ``min_blocks`` blocks remain).
    n_blocks : (L,) int array
        Number of blocks at each level, ``n // block_size``.
    stderr : (L, ...) array
        Standard error of the mean estimated from the block means at each level,
        ``std(block means, ddof=1) / sqrt(n_blocks)``; it rises with the block
        size until the blocks are longer than the correlation time (the plateau).
    stderr_err : (L, ...) array
        Statistical uncertainty of ``stderr``, ``stderr / sqrt(2 (n_blocks - 1))``.
    level : (...) int array
        Chosen level per component: the smallest block size B with
        ``B**3 > 2 n (stderr[B] / stderr[1])**4`` (Lee et al. 2011, Eq. 14);
        if no level with at least ``min_blocks`` blocks satisfies it, the last one.
    converged : (...) bool array
        Whether the chosen level satisfies the criterion (False: the series is
        too short for its correlation time and the error bar is likely too small).
    """

    n: int
    block_size: np.ndarray
    n_blocks: np.ndarray
    stderr: np.ndarray
    stderr_err: np.ndarray
    level: np.ndarray
    converged: np.ndarray

    @property
    def chosen_stderr(self):
        """Standard error at the chosen level (trailing shape)."""
        return _pick(self.level, self.stderr)

    @property
    def chosen_n_blocks(self):
        """Number of blocks at the chosen level (trailing shape)."""
        return self.n_blocks[self.level]


def blocking(samples, min_blocks=MIN_BLOCKS):
    """Blocking analysis of ``samples`` (n, ...) along axis 0.

    Parameters
    ----------
    samples : array_like, (n, ...)
        Time series, equally spaced samples along axis 0.
    min_blocks : int
        Fewest blocks a level may have (>= 2).

    Returns
    -------
    Blocking
    """
    if isinstance(min_blocks, bool) or int(min_blocks) != min_blocks or min_blocks < 2:
        raise SetupError(f"blocking: min_blocks must be an integer >= 2, got {min_blocks}")
    x = _series(samples, "blocking", int(min_blocks))
    n = x.shape[0]
    sizes = [1]
    while n // (2 * sizes[-1]) >= min_blocks:
        sizes.append(2 * sizes[-1])
    sizes = np.array(sizes)
    nbs = n // sizes
    se = np.stack([_block_means(x, b).std(axis=0, ddof=1) / np.sqrt(nb) for b, nb in zip(sizes, nbs)])
    se_err = se / np.sqrt(2.0 * (nbs - 1)).reshape((-1,) + (1,) * (x.ndim - 1))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(se[0] > 0, se / se[0], 1.0)  # a constant series: no correlation
    crit = (sizes.astype(float) ** 3).reshape((-1,) + (1,) * (x.ndim - 1)) > 2.0 * n * ratio**4
    converged = crit.any(axis=0)
    level = np.where(converged, np.argmax(crit, axis=0), len(sizes) - 1)
    return Blocking(n, sizes, nbs, se, se_err, level.astype(int), converged)


def block_average(samples, n_blocks=None, min_blocks=MIN_BLOCKS):
    """Time average of ``samples`` and its standard error by block averaging.

    The mean is over all n samples. The standard error is
    ``std(block means, ddof=1) / sqrt(nb)`` over nb equal blocks (the first
    ``n % nb`` samples, nearest the start of the window, are left out of the
    blocks). It is honest when the blocks are longer than the correlation time
    of the series, so their means are nearly independent.

    Parameters
    ----------
    samples : array_like, (n, ...)
        Time series along axis 0; any trailing shape, each component on its own.
    n_blocks : int, optional
        Number of blocks. Default: chosen per component by :func:`blocking`
        (block sizes 1, 2, 4, ...; the smallest B with
        ``B**3 > 2 n (SE(B) / SE(1))**4``, Lee et al. 2011), at least ``min_blocks``.
    min_blocks : int
        Fewest blocks of the automatic choice.

    Returns
    -------
    mean : array, trailing shape (a scalar for a 1-D series)
    stderr : array, trailing shape
        Standard error of the mean.
    n_blocks : int array, trailing shape
        Blocks used per component.
    """
    x = _series(samples, "block_average", 2)
    mean = x.mean(axis=0)
    if n_blocks is None:
        b = blocking(x, min_blocks)
        stderr, nb = b.chosen_stderr, b.chosen_n_blocks
    else:
        k = _explicit_blocks(n_blocks, x.shape[0], 2, "block_average")
        blocks = _block_means(x, x.shape[0] // k)
        stderr = blocks.std(axis=0, ddof=1) / np.sqrt(k)
        nb = np.full(x.shape[1:], k, dtype=int)
    return mean[()], np.asarray(stderr)[()], np.asarray(nb)[()]


def correlation_time(samples, n_blocks=None, min_blocks=MIN_BLOCKS):
    """Integrated autocorrelation time in sample intervals, from block averaging.

    ``tau = n SE**2 / (2 var)``, so ``SE**2 = 2 tau var / n``; 1/2 for white
    noise, ``(1 + phi) / (2 (1 - phi))`` for an AR(1) series with coefficient phi.
    The number of independent samples is ``n / (2 tau)``.
    """
    x = _series(samples, "correlation_time", 2)
    _, se, _ = block_average(x, n_blocks, min_blocks)
    var = x.var(axis=0, ddof=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = np.where(var > 0, x.shape[0] * np.asarray(se) ** 2 / (2.0 * var), 0.5)
    return tau[()]


def _line_fit(t, y):
    """Least-squares slope of y (m, ...) against t (m,), its standard error and residual mean square."""
    tc = t - t.mean()
    stt = np.sum(tc**2)
    shape = (-1,) + (1,) * (y.ndim - 1)
    slope = np.tensordot(tc, y - y.mean(axis=0), axes=(0, 0)) / stt
    resid = y - y.mean(axis=0) - slope * tc.reshape(shape)
    dof = len(t) - 2
    slope_err = np.sqrt(np.sum(resid**2, axis=0) / dof / stt)
    return slope, slope_err, resid


def drift(samples, n_blocks=None, min_blocks=DRIFT_MIN_BLOCKS):
    """Change of a series across its window, with its error bar: the thesis's (9.19) as a number.

    A straight line is fitted by least squares to the block means (against the
    block mid-times); the drift is its change across the whole window,
    ``slope * n`` (n sample intervals), so ``drift / (n dt)`` is the time average
    of dA/dt that (9.19) requires to vanish. Its error bar is the standard error
    of the fitted slope from the scatter of the block means about the line
    (nb - 2 degrees of freedom), times n. The blocks are chosen by the blocking
    analysis of the residuals of a straight-line fit to all samples (so the drift
    itself does not lengthen the blocks), with at least ``min_blocks`` blocks.

    For a stationary series with correlation time tau the error bar of the
    drift is about sqrt(12) = 3.5 times the standard error of the mean.

    Parameters
    ----------
    samples : array_like, (n, ...)
    n_blocks : int, optional
        Number of blocks (>= 3); default automatic.
    min_blocks : int
        Fewest blocks of the automatic choice (>= 3).

    Returns
    -------
    drift, drift_err : arrays, trailing shape
    n_blocks : int array, trailing shape
    """
    if isinstance(min_blocks, bool) or int(min_blocks) != min_blocks or min_blocks < 3:
        raise SetupError(f"drift: min_blocks must be an integer >= 3, got {min_blocks}")
    x = _series(samples, "drift", 3 if n_blocks is not None else int(min_blocks))
    n = x.shape[0]
    t = np.arange(n, dtype=float)
    if n_blocks is None:
        _, _, resid = _line_fit(t, x)
        b = blocking(resid, min_blocks)
        sizes, levels = b.block_size, b.level
    else:
        k = _explicit_blocks(n_blocks, n, 3, "drift")
        sizes, levels = np.array([n // k]), np.zeros(x.shape[1:], dtype=int)
    fits = [_line_fit(_block_means(t, s), _block_means(x, s))[:2] for s in sizes]
    slope = _pick(levels, np.stack([f[0] for f in fits]))
    slope_err = _pick(levels, np.stack([f[1] for f in fits]))
    nb = (n // sizes)[levels]
    return (slope * n)[()], (slope_err * n)[()], np.asarray(nb)[()]


def drift_statistic(samples, n_blocks=None, min_blocks=DRIFT_MIN_BLOCKS):
    """``drift / drift_err`` of :func:`drift` (trailing shape): the drift in its own error bars.

    For a stationary series it is Student-t distributed with nb - 2 degrees of
    freedom (about standard normal for many blocks); a series that is exactly a
    straight line gives +-inf, a constant one 0.
    """
    d, err, _ = drift(samples, n_blocks, min_blocks)
    d, err = np.asarray(d), np.asarray(err)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(err > 0, d / np.where(err > 0, err, 1.0), np.where(d == 0, 0.0, np.sign(d) * np.inf))
    return z[()]


def stationary(samples, threshold=STATIONARY_THRESHOLD, n_blocks=None, min_blocks=DRIFT_MIN_BLOCKS):
    """Whether each component of a series is stationary over its window (thesis 9.19).

    True where ``|drift_statistic| < threshold``: the series shows no trend
    larger than ``threshold`` error bars of the trend. Applied to the kinetic
    energy this is (9.19), <dK/dt>_time = 0, within its statistical error;
    applied to the stress it checks the quantity being averaged.

    Returns
    -------
    bool array, trailing shape (a numpy bool for a 1-D series)
    """
    if not threshold > 0:
        raise SetupError(f"stationary: threshold must be > 0 (error bars of the drift), got {threshold}")
    return (np.abs(np.asarray(drift_statistic(samples, n_blocks, min_blocks))) < threshold)[()]
