"""Block averaging and the drift test on synthetic series with known statistics."""

import numpy as np
import pytest

from rvelab.errors import SetupError
from rvelab.statistics import (
    block_average,
    blocking,
    correlation_time,
    drift,
    drift_statistic,
    stationary,
)


def ar1(n, phi, shape=(), seed=0):
    """x_t = phi x_{t-1} + e_t, unit-variance e, started in the stationary distribution."""
    rng = np.random.default_rng(seed)
    e = rng.standard_normal((n, *shape))
    x = np.empty_like(e)
    x[0] = e[0] / np.sqrt(1 - phi**2)
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    return x


def ar1_stderr(n, phi):
    """Exact standard error of the mean of n samples of the AR(1) series."""
    k = np.arange(1, n)
    return np.sqrt((1 + 2 * np.sum((1 - k / n) * phi**k)) / (n * (1 - phi**2)))


@pytest.mark.parametrize("n, phi", [(16384, 0.9), (2000, 0.8), (500, 0.5)])
def test_ar1_stderr_matches_the_exact_one(n, phi):
    """64 independent AR(1) series in one (n, 8, 8) array: trailing shapes are analysed per component."""
    x = ar1(n, phi, (8, 8), seed=n)
    mean, se, nb = block_average(x)
    assert mean.shape == se.shape == nb.shape == (8, 8)
    exact = ar1_stderr(n, phi)
    assert np.sqrt(np.mean(se**2)) == pytest.approx(exact, rel=0.2)
    # and it is the scatter of the 64 means about the true mean 0
    assert np.sqrt(np.mean(mean**2)) == pytest.approx(exact, rel=0.25)
    # the naive std/sqrt(n) is too small by the square root of the statistical inefficiency
    naive = np.mean(x.std(axis=0, ddof=1) / np.sqrt(n))
    assert naive == pytest.approx(exact / np.sqrt((1 + phi) / (1 - phi)), rel=0.1)
    # integrated autocorrelation time (1 + phi) / (2 (1 - phi)) within 20 %
    assert np.mean(correlation_time(x)) == pytest.approx((1 + phi) / (2 * (1 - phi)), rel=0.2)


def test_white_noise_stderr_is_std_over_sqrt_n():
    n = 20000
    x = np.random.default_rng(3).standard_normal((n, 32))
    _, se, nb = block_average(x)
    naive = x.std(axis=0, ddof=1) / np.sqrt(n)
    assert np.mean(se / naive) == pytest.approx(1.0, abs=0.03)
    assert np.all(np.abs(se / naive - 1) < 0.25)
    assert np.all(nb >= 100)  # no correlation: many short blocks


def test_explicit_block_count_and_scalar_series():
    x = ar1(1000, 0.5, seed=7) + 3.0
    mean, se, nb = block_average(x, n_blocks=10)
    assert np.ndim(mean) == 0 and nb == 10
    assert mean == pytest.approx(x.mean(), rel=1e-15)
    blocks = x.reshape(10, 100).mean(axis=1)
    assert se == pytest.approx(blocks.std(ddof=1) / np.sqrt(10), rel=1e-12)
    # the first n % nb samples are left out of the blocks
    _, se7, _ = block_average(x, n_blocks=7)
    b7 = x[1000 - 7 * 142 :].reshape(7, 142).mean(axis=1)
    assert se7 == pytest.approx(b7.std(ddof=1) / np.sqrt(7), rel=1e-12)


def test_blocking_curve_rises_to_a_plateau():
    phi = 0.95
    b = blocking(ar1(2**14, phi, (16,), seed=11))
    assert list(b.block_size[:4]) == [1, 2, 4, 8] and b.n_blocks[0] == 2**14
    assert np.all(b.converged)
    ratio2 = (b.stderr / b.stderr[0]) ** 2  # (levels, 16)
    g = (1 + phi) / (1 - phi)  # statistical inefficiency: the plateau of SE(B)^2 / SE(1)^2
    chosen = np.take_along_axis(ratio2, b.level[None], axis=0)[0]
    assert np.mean(chosen) == pytest.approx(g, rel=0.2)
    assert np.all(np.diff(ratio2.mean(axis=1)[:6]) > 0)  # rising while B < the correlation time
    assert np.all(b.block_size[b.level] >= 2 * g)  # the chosen blocks are longer than it
    assert np.allclose(b.stderr_err, b.stderr / np.sqrt(2 * (b.n_blocks[:, None] - 1)))


def test_too_short_a_series_is_flagged_not_converged():
    b = blocking(ar1(64, 0.99, seed=5))  # correlation time ~100 samples > the series
    assert not b.converged and b.n_blocks[b.level] == 4


def test_drift_of_a_straight_line_plus_noise_is_measured():
    n = 4000
    x = ar1(n, 0.8, (50,), seed=1)
    slope = 0.001
    d, err, _ = drift(x + slope * np.arange(n)[:, None])
    assert np.mean(d) == pytest.approx(slope * n, rel=0.1)
    # the error bar of the drift is honest (scatter of the 50 drifts) and about sqrt(12) error bars of the mean
    assert np.std(d) == pytest.approx(np.sqrt(np.mean(err**2)), rel=0.3)
    _, se, _ = block_average(x)
    assert np.sqrt(np.mean(err**2)) / np.sqrt(np.mean(se**2)) == pytest.approx(np.sqrt(12), rel=0.2)


def test_stationary_true_for_stationary_false_for_a_drift_of_a_few_error_bars():
    n, phi = 2000, 0.8
    x = ar1(n, phi, (200,), seed=2)
    assert np.mean(stationary(x)) >= 0.96  # false alarms: |t| >= 3 with >= 6 degrees of freedom
    assert np.all(np.abs(drift_statistic(x)) < 5)
    # a drift of 5 error bars of the drift (about 17 error bars of the mean) over the window
    _, err, _ = drift(x)
    ramp = 5 * np.sqrt(np.mean(err**2)) * np.arange(n)[:, None] / n
    assert np.mean(~stationary(x + ramp)) >= 0.9
    # one series each way, as a driver sees it
    assert stationary(x[:, 0]) and not stationary(x[:, 0] + 8 * err[0] * np.arange(n) / n)
    # the time-average rate of change (9.19) of an exactly linear ramp is not zero at all
    assert drift_statistic(np.arange(100.0)) == np.inf and stationary(np.ones(100))


def test_bad_input_is_refused_with_the_value():
    with pytest.raises(SetupError, match=r"at least 2 samples .* got shape \(1,\)"):
        block_average([1.0])
    with pytest.raises(SetupError, match=r"n_blocks must be an integer from 2 to the number of samples 10, got 11"):
        block_average(np.zeros(10), n_blocks=11)
    with pytest.raises(SetupError, match="NaN or inf"):
        block_average([1.0, np.nan, 2.0])
    with pytest.raises(SetupError, match=r"threshold must be > 0 .* got 0"):
        stationary(np.zeros(100), threshold=0)
    with pytest.raises(SetupError, match=r"drift: need a time series of at least 8 samples"):
        drift(np.zeros(5))
