"""Figures of a run (the paper's Fig. 1–6), drawn with matplotlib's object interface.

Each function draws on the given axes (or a new figure) and returns the figure, so scripts can
compose them or save them directly with :func:`save`. New figures come from :func:`subplots`:
they belong to no pyplot window, so drawing needs no GUI and importing this module leaves the
user's matplotlib backend as it was.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from .result import SimulationResult

_AXIS = "xyz"


def subplots(*args, figsize=None, layout=None, dpi=None, **kwargs):
    """A new figure (``figsize`` [in], ``layout``, ``dpi``) and its axes, as
    ``pyplot.subplots`` gives them, but outside pyplot (no window, no backend change)."""
    figure = Figure(figsize=figsize, layout=layout, dpi=dpi)
    return figure, figure.subplots(*args, **kwargs)


def legend_outside(target, **kwargs) -> None:
    """The legend of ``target`` outside its data: to the right of an axes, or, for a figure
    (a legend shared by its panels), below them. No legend covers data or a title.

    Needs ``layout="constrained"`` (as :func:`subplots` figures here use) to make room."""
    if isinstance(target, Figure):  # below the panels, clear of their titles and suptitle
        handles, labels = target.axes[0].get_legend_handles_labels()
        kwargs.setdefault("ncols", min(3, len(labels)))
        target.legend(handles, labels, loc="outside lower center", **kwargs)
    else:
        target.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                      **kwargs)


def _axes(ax):
    if ax is None:
        fig, ax = subplots(figsize=(6.4, 4.0), layout="constrained")
        return fig, ax
    return ax.figure, ax


def _finish(ax, ylabel: str, title: str, ncol: int = 2) -> None:
    """Axis labels, grid and legend of a time plot."""
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    legend_outside(ax, ncol=max(1, ncol // 2), fontsize="small" if ncol > 2 else None)
    ax.set_title(title)


#: Smallest extent [m] along a world axis for a path to count as moving along it.
MOVES = 1e-6


def path_plane(xd: np.ndarray) -> str | None:
    """The plane of the world frame that a path X_d (n × 3) [m] lies in, by its axes in xyz
    order (``"xy"``, ``"xz"``, ``"yz"``): the two of largest extent; None for a spatial path
    (it moves more than :data:`MOVES` along all three)."""
    extent = np.ptp(np.asarray(xd, dtype=float), axis=0)
    if np.all(extent > MOVES):
        return None
    i, j = sorted(np.argsort(-extent, kind="stable")[:2])
    return _AXIS[i] + _AXIS[j]


def plot_plane(result: SimulationResult, plane: str | None = None, ax=None,
               title: str | None = None):
    """Desired and actual tip paths [m] (Fig. 1): in ``plane`` of the world frame, by default
    the plane the desired path lies in (:func:`path_plane`), or in 3-D for a spatial path
    (on 3-D axes, a new figure's or ``ax`` made with ``projection="3d"``)."""
    plane = plane or path_plane(result.xd)
    if plane is None:
        return _plot_space(result, ax, title)
    fig, ax = _axes(ax)
    i, j = _AXIS.index(plane[0]), _AXIS.index(plane[1])
    ax.plot(result.xd[:, i], result.xd[:, j], "k--", lw=1.2, label="desired $X_d$")
    ax.plot(result.x[:, i], result.x[:, j], color="tab:orange", lw=1.0, label="actual $X$")
    ax.plot(result.x[0, i], result.x[0, j], "o", color="tab:orange", ms=4)
    ax.set_xlabel(f"{plane[0]} [m]")
    ax.set_ylabel(f"{plane[1]} [m]")
    ax.set_aspect("equal", adjustable="datalim")
    legend_outside(ax)
    ax.set_title(title or f"Tracking in the {plane} plane")
    return fig


def _plot_space(result: SimulationResult, ax, title: str | None):
    """:func:`plot_plane` of a spatial path: X_d and X on 3-D axes, equal scales."""
    if ax is None:
        fig = Figure(figsize=(6.4, 5.0), layout="constrained")
        ax = fig.add_subplot(projection="3d")
    fig = ax.figure
    ax.plot(*result.xd.T, "k--", lw=1.2, label="desired $X_d$")
    ax.plot(*result.x.T, color="tab:orange", lw=1.0, label="actual $X$")
    ax.plot(*result.x[:1].T, "o", color="tab:orange", ms=4)
    ax.set(xlabel="x [m]", ylabel="y [m]")
    ax.set_zlabel("z [m]", labelpad=12)  # clear of the tick labels
    ax.locator_params(nbins=4)  # the ticks of a short axis stay apart
    ax.set_box_aspect(np.maximum(np.ptp(np.vstack([result.xd, result.x]), axis=0), 1e-3))
    legend_outside(ax)
    ax.set_title(title or "Tracking in 3-D")
    return fig


def plot_error(result: SimulationResult, ax=None, title: str | None = None):
    """Task-space error components X̃ = X_d − X [mm] and its norm vs time (Fig. 2, 5)."""
    fig, ax = _axes(ax)
    err = 1e3 * (result.xd - result.x)
    for k in result.task_axes:
        ax.plot(result.t, err[:, k], lw=0.9, label=f"$\\tilde X_{_AXIS[k]}$")
    ax.plot(result.t, 1e3 * result.error, "k", lw=1.2, label="$\\|\\tilde X\\|$")
    _finish(ax, "tracking error [mm]", title or "Task-space tracking error")
    return fig


#: A voltage whose total variation exceeds this [V/s] chatters (a smooth run here: ~9 V/s); its
#: plot adds a zoomed window of :data:`ZOOM_S` where the switching can be seen.
CHATTER_V_PER_S = 500.0
ZOOM_S = 0.05


def chattering_window(result: SimulationResult, width: float = ZOOM_S) -> tuple[int, int] | None:
    """Sample range [start, stop) of the ``width`` [s] window where the applied voltage varies
    most (total variation summed over the motors), or None when the voltage does not chatter
    (total variation per second ≤ :data:`CHATTER_V_PER_S`) or the run is shorter."""
    t, v = result.t, result.voltage
    if len(t) < 3 or t[-1] - t[0] <= width:
        return None
    steps = np.abs(np.diff(v, axis=0)).sum(axis=1)
    if steps.sum() / (t[-1] - t[0]) <= CHATTER_V_PER_S:
        return None
    n = max(2, int(round(width / (t[1] - t[0]))))
    moving = np.convolve(steps, np.ones(n - 1), mode="valid")  # variation of each window
    start = int(np.argmax(moving))
    return start, start + n


def plot_voltage(result: SimulationResult, ax=None, names: list[str] | None = None,
                 title: str | None = None):
    """Applied motor voltages [V] vs time, with ±v_max (Fig. 3, 6).

    A chattering voltage (:func:`chattering_window`) on a new figure gets a second panel: the
    50 ms where it switches most, drawn sample by sample with markers, so that the switching
    and every motor's trace can be seen (over the whole run they fill a band between ±v_max).
    """
    window = chattering_window(result) if ax is None else None
    if window is not None:
        fig, (ax, zoom) = subplots(2, 1, figsize=(6.4, 6.4), layout="constrained")
    else:
        fig, ax = _axes(ax)
    vmax = float(np.max(result.v_max))
    axes = [ax] if window is None else [ax, zoom]
    for k, axis in enumerate(axes):
        cut = slice(None) if k == 0 else slice(*window)
        for j in range(result.voltage.shape[1]):
            label = names[j] if names else f"motor {j + 1}"
            # a thinner line over a wider one, so that no motor's trace hides another's
            axis.plot(result.t[cut], result.voltage[cut, j], lw=1.6 - 0.5 * j / 2, alpha=0.8,
                      marker="." if k else None, ms=3, label=label, zorder=3 + j)
        axis.axhline(vmax, color="r", ls=":", lw=1.0, label=f"±{vmax:g} V limit")
        axis.axhline(-vmax, color="r", ls=":", lw=1.0)
    _finish(ax, "voltage [V]", title or "Motor voltages")
    if window is not None:
        t0, t1 = result.t[window[0]], result.t[window[1] - 1]
        ax.axvspan(t0, t1, color="0.85", zorder=0)
        _finish(zoom, "voltage [V]", f"the {1e3 * ZOOM_S:g} ms of most switching "
                                      f"({t0:.3f}–{t1:.3f} s), every sample")
    return fig


def plot_coefficients(result: SimulationResult, ax=None, title: str | None = None):
    """Estimated series coefficients P̂(t) (Fig. 4)."""
    fig, ax = _axes(ax)
    coeffs = result.coefficients
    for k in range(coeffs.shape[1]):
        ax.plot(result.t, coeffs[:, k], lw=0.9, label=f"$\\hat a_{{{k}}}$" if k < 12 else None)
    _finish(ax, "coefficient [V]", title or "Legendre coefficients $\\hat P$", ncol=4)
    return fig


def plot_bounds(results: dict[str, SimulationResult], ax=None, title: str | None = None):
    """The bound each robust run used: η̂ = P̂ᵀξ of the Legendre law, η of eq. (8) [V]."""
    fig, ax = _axes(ax)
    for label, result in results.items():
        if np.all(np.isnan(result.bound)):
            continue
        ax.plot(result.t, result.bound, lw=1.0, label=label)
    _finish(ax, "bound [V]", title or "Uncertainty bound: estimate $\\hat\\eta$ vs known $\\eta$",
            ncol=1)
    return fig
