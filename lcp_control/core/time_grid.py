"""The times [s] the RK4 stages of a run see: one grid for every table computed per stage tick.

A run of RK4 steps of ``dt`` from ``t0`` has t_k = t0 + k dt. Step k evaluates its four stages
at t_k, t_k + dt/2 (twice) and t_k + dt: stage ticks 2k, 2k + 1, 2k + 1 and 2k + 2, so steps
begin … end − 1 have 2 (end − begin) + 1 ticks. The compiled loop
(``lcp_control/csrc/core/integrator.cpp``) computes t_k as ``t0 + dt * k`` and the midpoint as
``t_k + 0.5 * dt``; :func:`stage_times` computes them the same way, so a table of φ(t) on it,
and the true max ‖φ(t)‖ taken from such a table before the run, are at the times the loop
advances the plant with. (The loop's fourth stage passes t_k + dt, which may differ from
t_{k+1} in the last bit; its tables are read at tick 2k + 2, the entry of t_{k+1}.)

X_d, Ẋ_d and a law's tabulated ξ(t) are sampled on :func:`tick_times` instead, t0 + tick·dt/2:
the grid they have been sampled on since the first release. It agrees with :func:`stage_times`
to the last bit or two, and keeping it keeps every published number.

A leaf module: it imports only NumPy.
"""

from __future__ import annotations

import numpy as np


def stage_times(t0: float, dt: float, begin: int, end: int) -> np.ndarray:
    """The time [s] of every stage tick of steps ``begin`` … ``end`` − 1 of a run from ``t0``
    with step ``dt`` [s]: t_k = t0 + k dt at tick 2(k − begin), t_k + dt/2 at the tick after
    it, for k = begin … end (2 (end − begin) + 1 entries).

    The midpoints are t_k + 0.5 dt, as the compiled loop computes them; the closed form
    t0 + (2k + 1) dt/2 differs from them in the last bit at many ticks (31 % of the midpoints
    for dt = 2 ms over 10 s).
    """
    steps = t0 + dt * np.arange(begin, end + 1)
    grid = np.empty(2 * (end - begin) + 1)
    grid[0::2] = steps
    grid[1::2] = steps[:-1] + 0.5 * dt
    return grid


def tick_times(t0: float, dt: float, begin: int, end: int) -> np.ndarray:
    """t0 + tick·dt/2 [s] for the stage ticks of steps ``begin`` … ``end`` − 1 (the run's ticks
    2 begin … 2 end): where the desired path and the law's functions of time are tabulated."""
    return t0 + 0.5 * dt * np.arange(2 * begin, 2 * end + 1)
