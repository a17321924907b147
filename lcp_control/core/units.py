"""The unit of every number in a result file.

A result key that ends in a unit suffix is in that unit: ``_mm``, ``_m``, ``_m2s`` (m²·s),
``_ms`` (m·s), ``_us`` (µs), ``_V``, ``_V_per_s``, ``_m_per_s``, ``_rad_per_s``, ``_A_s``
(A·s), ``_s``, ``_Hz``, ``_A``, ``_rad``, ``_kg``; ``_fraction``, ``_ratio`` and ``_1`` are
dimensionless (``_1`` for a law's unitless state, ``max_abs_state_1``). The inputs a file
repeats (a law's parameters, a controller's and a sensor's parameters) keep their Python
names; their units are :data:`UNITS`, written into every ``results.json`` and
``summary.json`` as ``"units"``.

In the SI units of this toolkit: Ĵ maps q̇ [rad/s] to Ẋ [m/s], so Ĵ is in m/rad (m/m on a
prismatic joint); K̂_r = K̂_b r̂⁻¹ is in V·s/rad; μ = X̃ᵀĴK̂_r⁻¹ of eq. (15) in m²/(V·s); P̂ and
η̂ = P̂ᵀξ in V (ξ is dimensionless); so γ of eq. (18) is in V²/m² and λ, which compares with
|η|‖μ‖, in m²/s.

A leaf module: it imports nothing.
"""

from __future__ import annotations

#: Unit suffixes of result keys, longest first (a key ends in one of them or is in UNITS).
SUFFIXES = ("_rad_per_s", "_V_per_s", "_m_per_s", "_m2s", "_fraction", "_ratio", "_A_s",
            "_mm", "_ms", "_us", "_Hz", "_rad", "_kg", "_m", "_V", "_s", "_A", "_1")

_SIGNAL = "the measured signal's: m for x, rad (m on a prismatic joint) for q, A for i"
_COUNT = "1 (a count)"
_LAW = "the law's own (its factory's docstring)"
#: A swept parameter of the registered laws (``law.KEY``, lcp_control.study.sweeps): the law's unit.
LAW_PREFIX = "law."

#: The unit of every numeric input a result file repeats, by its key.
UNITS: dict[str, str] = {
    # a law's parameters (law.parameters, its factory's keywords) and lcp-bench's study
    "record_every": "steps", "center": "m", "radius": "m", "period": "s", "ramp": "s",
    "q0": "rad (m on a prismatic joint)", "kp": "1/s", "gamma": "V²/m²", "lam": "m²/s",
    "lambda": "m²/s", "beta": "1/s", "initial_scale": "V", "seed": _COUNT, "terms": _COUNT,
    "sizes": _COUNT, "basis_horizon": "s", "leakage_gain": "1/s (sigma) or V·s/m² (e-mod)",
    "projection_bound": "V", "rate": "Hz", "delay": "controller samples",
    "noise_seed": _COUNT, "disturbance_bound": "V",
    # a controller's parameters (Law.describe)
    "posture_gain": "1/s", "jacobian_scale": "1", "k_r_scale": "1", "k_r_hat": "V·s/rad",
    "true_jacobian_scale": "1", "inverse_damping": "m (a singular value of Ĵ)",
    "singular_threshold": "m (a singular value of Ĵ)", "basis_window": "s",
    "initial_coefficients": "V",
    # the baselines' parameters (lcp_control.control.baselines)
    "rho": "V", "fourier_terms": _COUNT, "epsilon": "m²/(V·s) (a radius in μ = X̃ᵀĴK̂_r⁻¹)",
    "fundamental_period": "s",
    "initial_weights": "V", "speed_gain": "1/s", "current_kp": "Ω (V/A)",
    "current_ki": "Ω/s (V/(A·s))",
    # a sensor's parameters (Sensing.describe)
    "noise": _SIGNAL, "bias": _SIGNAL, "resolution": _SIGNAL, "range": _SIGNAL,
    "bandwidth": "Hz", "counts": "counts per revolution (per metre on a prismatic joint)",
    "tau": "s",
    # a study's bookkeeping
    "index": _COUNT, "runs": _COUNT, "runs_simulated": _COUNT, "runs_reused": _COUNT,
}


#: Units of the keys inside an entry of these names (at any depth below it), where the same
#: key means another thing elsewhere: a motor's parameters, a Monte-Carlo run's draws.
WITHIN: dict[str, dict[str, str]] = {
    "motors": {"resistance": "Ω", "inductance": "H", "k_b": "V·s/rad",
               "rotor_inertia": "kg·m²", "damping": "N·m·s/rad",
               "gear": "rad/rad (m/rad on a prismatic joint)", "v_max": "V"},
    # a Monte-Carlo row's draws (lcp_control.model.variations names them): factors, but the payload
    "draws": {"*": "1 (a factor on the nominal value, or per joint on the stated drive level)",
              "payload": "kg"},
    # a Monte-Carlo row's varied fields of the experiment (their dotted names): their values
    "varied": {"*": "the field's own (lcp-bench keys lists each field's unit)"},
    # a run's path (TaskPath.describe: lcp_control.paths.curves and lcp_control.paths)
    "path": {"center": "m", "radius": "m", "period": "s", "ramp": "s", "phase": "rad",
             "points": "m", "dwell": "s", "durations": "s", "v_max": "m/s", "a_max": "m/s²",
             "arrival_times": "s", "rows": _COUNT, "start": "s", "end": "s"},
    # a registered law's parameters (law.parameters; a row's controller_parameters →
    # law → parameters): their units are the law's own
    "law_parameters": {"*": _LAW},
    "law": {"*": _LAW},
    # the paper's printed C_f of each scenario (examples/reproduction.py): its unit is not
    # stated in the paper
    "paper_C_f": {"*": "the paper's own (not stated)"},
}


def _suffix(key: str) -> str | None:
    return next((suffix[1:] for suffix in SUFFIXES if key.endswith(suffix)), None)


def unit_of(key: str, within: tuple[str, ...] = ()) -> str | None:
    """The unit of a result key: its suffix's; else, for the nearest of the enclosing entries
    ``within`` (outermost first) that says, its entry in :data:`WITHIN` or its own suffix (a
    number under ``C_f_mm``, such as its median, is in mm); a swept ``law.KEY`` is in the
    law's own unit; else its entry in :data:`UNITS`; None: none of these."""
    if (unit := _suffix(key)) is not None:
        return unit
    if key.startswith(LAW_PREFIX):
        return _LAW
    for outer in reversed(within):
        if outer in WITHIN:  # "*": every other key within it
            return WITHIN[outer].get(key, WITHIN[outer].get("*"))
        if (unit := _suffix(outer)) is not None:
            return unit
    return UNITS.get(key)


def units_table() -> dict:
    """The ``"units"`` entry of a result file: the suffix rule and :data:`UNITS`."""
    return {
        "rule": "a key ending in " + ", ".join(SUFFIXES) + " is in that unit (fraction, "
                "ratio and 1: dimensionless; m2s: m²·s; ms: m·s; A_s: A·s), and so is every "
                "number under it "
                "(a median of C_f_mm is in mm); every other number's unit is here",
        "keys": dict(UNITS),
        "within": {outer: dict(keys) for outer, keys in WITHIN.items()},
    }
