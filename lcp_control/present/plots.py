"""Figures of a run (the paper's Fig. 1–6), drawn with matplotlib's object interface.

The public helpers, each taking a result (a saved one too, :func:`lcp_control.load_result`):

* :func:`plot_overview` — one run at a glance: task error, voltages, currents, bound;
* :func:`plot_compare` — several runs: their task errors and largest voltages;
* :func:`plot_plane` (Fig. 1), :func:`plot_error` (Fig. 2, 5), :func:`plot_voltage`
  (Fig. 3, 6), :func:`plot_coefficients` (Fig. 4), :func:`plot_current`,
  :func:`plot_robust`, and :func:`plot_bounds` of several runs.

Traces of the joints are labelled with the robot's joint names (:func:`joint_labels`); a
voltage axis keeps to its signal and marks the limit ±v_max (:func:`voltage_limits`).

Each function draws on the given axes (or a new figure) and returns the figure, so scripts can
compose them or save them directly with :func:`lcp_control.core.files.write_figure`. New figures
come from :func:`subplots`: they belong to no pyplot window, so drawing needs no GUI and
importing this module leaves the user's matplotlib backend as it was.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from lcp_control.sim.result import SimulationResult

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


#: The voltage limits ±v_max are drawn as lines when the signal reaches this fraction of them;
#: below it the axis keeps to the signal (within :data:`VOLTAGE_PAD` of its range each side)
#: and the limit is written in a corner, so a 5 V signal is not squashed by ±40 V lines.
LIMIT_SHOWN_FRACTION = 0.5
#: Padding of a voltage axis, each side, as a fraction of the signal's range.
VOLTAGE_PAD = 0.08


def joint_labels(result: SimulationResult, names: list[str] | None = None) -> list[str]:
    """One legend label per motor: ``names``, else the run's joint names (``dof_names``),
    else ``motor 1``, ``motor 2``, …"""
    nv = result.voltage.shape[1]
    for given in (names, list(result.dof_names)):
        if given and len(given) == nv:
            return list(given)
    return [f"motor {j + 1}" for j in range(nv)]


def voltage_limits(ax, v: np.ndarray, v_max: float) -> bool:
    """Fit the voltage axis ``ax`` to the signal ``v`` [V] and mark the limit ±``v_max`` [V]:
    as dotted lines when max|v| ≥ :data:`LIMIT_SHOWN_FRACTION` · v_max (the axis then spans
    them too), else as a note in the upper corner and the axis on the signal alone. Returns
    whether the lines were drawn."""
    finite = v[np.isfinite(v)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (-1.0, 1.0)
    shown = max(abs(lo), abs(hi)) >= LIMIT_SHOWN_FRACTION * v_max
    if shown:
        ax.axhline(v_max, color="r", ls=":", lw=1.0, label=f"±{v_max:g} V limit")
        ax.axhline(-v_max, color="r", ls=":", lw=1.0)
        lo, hi = min(lo, -v_max), max(hi, v_max)
    else:
        ax.text(0.99, 0.98, f"limit ±{v_max:g} V (off scale)", transform=ax.transAxes,
                ha="right", va="top", fontsize="small", color="r")
    span = hi - lo if hi > lo else max(abs(hi), 1.0)
    ax.set_ylim(lo - VOLTAGE_PAD * span, hi + VOLTAGE_PAD * span)
    return shown


def plot_voltage(result: SimulationResult, ax=None, names: list[str] | None = None,
                 title: str | None = None):
    """Applied motor voltages [V] vs time (Fig. 3, 6), one trace per joint labelled with its
    name (:func:`joint_labels`), the limit ±v_max marked by :func:`voltage_limits`.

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
    labels = joint_labels(result, names)
    axes = [ax] if window is None else [ax, zoom]
    for k, axis in enumerate(axes):
        cut = slice(None) if k == 0 else slice(*window)
        for j, label in enumerate(labels):
            # a thinner line over a wider one, so that no motor's trace hides another's
            axis.plot(result.t[cut], result.voltage[cut, j], lw=1.6 - 0.5 * j / 2, alpha=0.8,
                      marker="." if k else None, ms=3, label=label, zorder=3 + j)
        voltage_limits(axis, result.voltage[cut], vmax)
    _finish(ax, "voltage [V]", title or "Motor voltages")
    if window is not None:
        t0, t1 = result.t[window[0]], result.t[window[1] - 1]
        ax.axvspan(t0, t1, color="0.85", zorder=0)
        _finish(zoom, "voltage [V]", f"the {1e3 * ZOOM_S:g} ms of most switching "
                                      f"({t0:.3f}–{t1:.3f} s), every sample")
    return fig


def plot_current(result: SimulationResult, ax=None, names: list[str] | None = None,
                 title: str | None = None):
    """Armature currents I_a [A] vs time, one trace per joint (:func:`joint_labels`)."""
    fig, ax = _axes(ax)
    for j, label in enumerate(joint_labels(result, names)):
        ax.plot(result.t, result.current[:, j], lw=1.0, label=label)
    _finish(ax, "current $I_a$ [A]", title or "Armature currents")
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


def plot_robust(result: SimulationResult, ax=None, title: str | None = None):
    """The bound the robust term used (η̂ = P̂ᵀξ or η of eq. 8) and ‖u_r‖ [V] vs time; a run
    without a robust term says so on the axes."""
    fig, ax = _axes(ax)
    if np.all(np.isnan(result.bound)):
        ax.text(0.5, 0.5, "no robust term", transform=ax.transAxes, ha="center",
                va="center")
        ax.set(xlabel="t [s]", ylabel="bound [V]", title=title or "Robust term")
        return fig
    ax.plot(result.t, result.bound, lw=1.2, label="bound $\\hat\\eta$ or $\\eta$")
    ax.plot(result.t, result.robust_voltage, lw=0.9, label="$\\|u_r\\|$")
    _finish(ax, "voltage [V]", title or "Robust term: bound and $\\|u_r\\|$", ncol=1)
    return fig


def run_label(result: SimulationResult) -> str:
    """``"robot, law"`` of a run, for titles and legends."""
    return f"{result.robot or '?'}, {result.law_name}"


def plot_overview(result: SimulationResult, title: str | None = None):
    """One run at a glance, on a new 2 × 2 figure: task error [mm] (:func:`plot_error`),
    voltages [V] (:func:`plot_voltage`), armature currents [A] (:func:`plot_current`) and the
    robust term's bound and ‖u_r‖ [V] (:func:`plot_robust`)."""
    fig, axes = subplots(2, 2, figsize=(12.0, 7.5), layout="constrained")
    plot_error(result, ax=axes[0, 0])
    plot_voltage(result, ax=axes[0, 1])
    plot_current(result, ax=axes[1, 0])
    plot_robust(result, ax=axes[1, 1])
    fig.suptitle(title or f"{run_label(result)}: $C_f$ = {result.metrics()['C_f_mm']:.4g} mm")
    return fig


def plot_compare(results, title: str | None = None):
    """Several runs side by side, on a new figure of two panels sharing t: the task error
    ‖X̃‖ [mm] and the largest applied voltage max_j |v_j| [V] of each run.

    ``results``: a mapping label → result, or a sequence of results (labelled
    ``"robot, law"``, :func:`run_label`)."""
    if not isinstance(results, dict):
        results = {f"{k + 1}: {run_label(r)}": r for k, r in enumerate(results)}
    fig, (ax_error, ax_volt) = subplots(2, 1, figsize=(7.5, 6.4), layout="constrained",
                                        sharex=True)
    for label, result in results.items():
        cost = result.metrics()["C_f_mm"]
        ax_error.plot(result.t, 1e3 * result.error, lw=1.0, label=f"{label} ($C_f$ {cost:.3g} mm)")
        ax_volt.plot(result.t, np.max(np.abs(result.voltage), axis=1), lw=1.0, label=label)
    ax_error.set(ylabel="$\\|\\tilde X\\|$ [mm]", title=title or "Task-space error")
    ax_volt.set(xlabel="t [s]", ylabel="max$_j$ $|v_j|$ [V]", title="Largest applied voltage")
    for ax in (ax_error, ax_volt):
        ax.grid(alpha=0.3)
        legend_outside(ax, fontsize="small")
    return fig
