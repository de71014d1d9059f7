"""Nelder–Mead over many independent problems at once (numpy arrays of simplices).

Each problem follows, step for step, the algorithm of
``scipy.optimize.minimize(method="Nelder-Mead")`` (non-adaptive coefficients,
scipy's default initial simplex, the same ``xatol``/``fatol`` stopping test and
the same ``maxiter`` count), so every problem ends at the minimum scipy would
find for it alone. What is batched is only the arithmetic: one call of the cost
function evaluates every problem that needs that kind of trial point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

RHO, CHI, PSI, SIGMA = 1.0, 2.0, 0.5, 0.5  # scipy's non-adaptive coefficients
NONZDELT, ZDELT = 0.05, 0.00025  # scipy's default initial simplex


@dataclass(frozen=True)
class Options:
    """Stopping rule shared with scipy: simplex spread ≤ xatol and value spread ≤ fatol."""

    xatol: float = 1e-4
    fatol: float = 1e-4
    maxiter: int | None = None  # scipy's default 200 · dimension

    def scipy_options(self, n_dim: int) -> dict:
        """The same options for scipy.optimize.minimize (maxfev unbounded, as here)."""
        return {"xatol": self.xatol, "fatol": self.fatol, "maxiter": self.iterations(n_dim)}

    def iterations(self, n_dim: int) -> int:
        return 200 * n_dim if self.maxiter is None else self.maxiter


@dataclass(frozen=True)
class Result:
    x: np.ndarray  # (n_problems, n_dim), best vertex
    fun: np.ndarray  # (n_problems,)
    iterations: np.ndarray  # (n_problems,), counted as scipy counts them
    converged: np.ndarray  # (n_problems,) bool: stopped by the tolerance test


def initial_simplex(x0: np.ndarray) -> np.ndarray:
    """scipy's default simplex around each start point: (n, d) -> (n, d+1, d)."""
    x0 = np.asarray(x0, float)
    n, d = x0.shape
    sim = np.repeat(x0[:, None, :], d + 1, axis=1)
    k = np.arange(d)
    diag = sim[:, k + 1, k]
    sim[:, k + 1, k] = np.where(diag != 0, (1 + NONZDELT) * diag, ZDELT)
    return sim


def minimize(cost, x0, args: tuple = (), options: Options = Options()) -> Result:
    """Minimise ``cost(x, *args_subset)`` for every row of ``x0`` (shape (n, d)).

    ``cost`` takes points of shape (m, d) and per-problem arrays ``args`` indexed
    by the first axis (already restricted to the m problems asked) and returns
    m values; it must not raise on bad points (return inf instead).
    """
    sim = initial_simplex(x0)
    n, npts, d = sim.shape
    fsim = np.stack([cost(sim[:, k], *args) for k in range(npts)], axis=1)
    sim, fsim = _sorted(sim, fsim)
    iterations = np.ones(n, dtype=int)
    converged = np.zeros(n, dtype=bool)
    active = np.ones(n, dtype=bool)
    for _ in range(options.iterations(d) - 1):
        converged |= active & _stop(sim, fsim, options)
        active &= ~converged
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        sim[idx], fsim[idx] = _step(cost, sim[idx], fsim[idx], [a[idx] for a in args])
        iterations[idx] += 1
    return Result(sim[:, 0].copy(), fsim[:, 0].copy(), iterations, converged)


def _stop(sim, fsim, options: Options) -> np.ndarray:
    xspread = np.abs(sim[:, 1:] - sim[:, :1]).max(axis=(1, 2))
    fspread = np.abs(fsim[:, :1] - fsim[:, 1:]).max(axis=1)
    return (xspread <= options.xatol) & (fspread <= options.fatol)


def _sorted(sim, fsim):
    order = np.argsort(fsim, axis=1, kind="stable")
    return np.take_along_axis(sim, order[:, :, None], axis=1), np.take_along_axis(fsim, order, axis=1)


def _step(cost, sim, fsim, args):
    """One scipy iteration (reflect, expand, contract or shrink) for every problem given."""
    worst = sim[:, -1]
    xbar = sim[:, :-1].mean(axis=1)
    xr = (1 + RHO) * xbar - RHO * worst
    fxr = cost(xr, *args)
    new_x, new_f = xr.copy(), fxr.copy()

    expand = fxr < fsim[:, 0]
    outside = ~expand & (fxr >= fsim[:, -2]) & (fxr < fsim[:, -1])
    inside = ~expand & (fxr >= fsim[:, -1])
    trials = (
        (expand, (1 + RHO * CHI) * xbar - RHO * CHI * worst, lambda f, m: f < fxr[m]),
        (outside, (1 + PSI * RHO) * xbar - PSI * RHO * worst, lambda f, m: f <= fxr[m]),
        (inside, (1 - PSI) * xbar + PSI * worst, lambda f, m: f < fsim[m, -1]),
    )
    shrink = np.zeros(len(sim), dtype=bool)
    for mask, point, better in trials:
        m = np.flatnonzero(mask)
        if m.size == 0:
            continue
        f = cost(point[m], *[a[m] for a in args])
        take = better(f, m)
        new_x[m[take]], new_f[m[take]] = point[m[take]], f[take]
        if mask is not expand:
            shrink[m[~take]] = True
    new_x[shrink], new_f[shrink] = worst[shrink], fsim[shrink, -1]
    sim, fsim = sim.copy(), fsim.copy()
    sim[:, -1], fsim[:, -1] = new_x, new_f
    s = np.flatnonzero(shrink)
    if s.size:
        sim[s], fsim[s] = _shrink(cost, sim[s], fsim[s], [a[s] for a in args])
    return _sorted(sim, fsim)


def _shrink(cost, sim, fsim, args):
    """Pull every vertex halfway to the best one (the old worst vertex included, as scipy)."""
    sim = sim.copy()
    fsim = fsim.copy()
    sim[:, 1:] = sim[:, :1] + SIGMA * (sim[:, 1:] - sim[:, :1])
    for k in range(1, sim.shape[1]):
        fsim[:, k] = cost(sim[:, k], *args)
    return sim, fsim
