"""One check per kind of value (lcp_control.model.validation), used by every module that takes one:
numbers in a range (experiment, sensing, controllers) and the planes of a circle (experiment,
paths)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import lcp_control as lc
from lcp_control.model import validation
from lcp_control.paths import curves as trajectories


# --- numbers --------------------------------------------------------------------------------------
@pytest.mark.parametrize(("kwargs", "message"), [
    ({"value": 0.0}, "f=0.0: expected a finite number > 0"),
    ({"value": -1, "strict": False}, "f=-1: expected a finite number ≥ 0"),
    ({"value": math.inf}, "f=inf: expected a finite number > 0"),
    ({"value": math.nan, "low": None}, "f=nan: expected a finite number"),
    ({"value": "slow", "strict": False}, "f='slow': expected a finite number ≥ 0"),
    ({"value": True}, "f=True: expected a finite number > 0"),
    ({"value": np.array(1.0)}, r"f=array\(1\.\): expected a finite number > 0"),
    ({"value": 0.0, "allow_inf": True}, r"f=0\.0: expected a number > 0 \(∞ allowed\)"),
    ({"value": math.nan, "allow_inf": True}, r"f=nan: expected a number > 0 \(∞ allowed\)"),
    ({"value": 2.0, "low": 2.0}, "f=2.0: expected a finite number > 2"),
])
def test_check_number_names_the_field_the_value_and_the_range(kwargs, message):
    value = kwargs.pop("value")
    with pytest.raises(lc.ParameterError, match=f"^{message}$"):
        validation.check_number("f", value, **kwargs)


def test_check_number_gives_floats_and_lets_infinity_through_only_when_asked():
    assert validation.check_number("f", 3) == 3.0 and type(validation.check_number("f", 3)) is float
    assert validation.check_number("f", 0, strict=False) == 0.0
    assert validation.check_number("f", -2.5, low=None) == -2.5
    assert validation.check_number("f", np.float64(0.5)) == 0.5
    assert validation.check_number("f", math.inf, allow_inf=True) == math.inf
    with pytest.raises(lc.ParameterError):
        validation.check_number("f", -math.inf, allow_inf=True)  # ∞ passes, −∞ is not > 0


@pytest.mark.parametrize(("build", "message"), [
    # an experiment field, a sensor model, a sampling rate, a controller gain, λ, a law's
    # bound: the same check, so the same words, whichever module takes the number (an
    # experiment's message may lead with where the value came from)
    (lambda n: lc.Experiment().replace({"sim.duration": -1.0}),
     r"(.*: )?sim\.duration=-1\.0: expected a finite number > 0"),
    (lambda n: lc.Experiment().replace({"law.kp": -1.0}),
     r"(.*: )?law\.kp=-1\.0: expected a finite number > 0"),
    (lambda n: lc.SensorModel(noise=-1.0), "SensorModel.noise=-1.0: expected a finite number ≥ 0"),
    (lambda n: lc.SensorModel(bias=math.nan), "SensorModel.bias=nan: expected a finite number"),
    (lambda n: lc.SensorModel(range=0.0),
     r"SensorModel.range=0.0: expected a number > 0 \(∞ allowed\)"),
    (lambda n: lc.Sampling(rate=True), "rate=True: expected a finite number > 0"),
    (lambda n: lc.Sensing(tau="fast"), "tau='fast': expected a finite number > 0"),
    (lambda n: lc.LegendreRobustLaw(n, lc.LegendreBasis(3, (0, 1)), gamma=-1.0),
     "gamma=-1.0: expected a finite number > 0"),
    (lambda n: lc.TaskSpaceLaw(n, posture_gain=math.inf),
     "posture_gain=inf: expected a finite number ≥ 0"),
    (lambda n: lc.ConventionalRobustLaw(n, n.motors, lam="small"),
     "lambda='small': expected a finite number > 0"),
    (lambda n: lc.ConventionalRobustLaw(n, n.motors, disturbance_bound=-0.1),
     "disturbance_bound=-0.1: expected a finite number ≥ 0"),
])
def test_every_module_checks_numbers_with_the_one_check(scara, scara_motors, build, message):
    nominal = lc.NominalModel(scara, scara_motors)
    with pytest.raises(lc.ParameterError, match=f"^{message}$"):
        build(nominal)


def test_sensing_keeps_infinite_range_and_bandwidth_as_none():
    model = lc.SensorModel(range=math.inf, bandwidth=math.inf, bias=-0.2)
    assert model.exact is False and math.isinf(model.range) and math.isinf(model.bandwidth)
    assert lc.SensorModel.adc(12, 25).range == 25.0


# --- planes ---------------------------------------------------------------------------------------
def test_the_experiment_and_the_paths_take_the_same_planes():
    """check_plane (path.plane, an arm's placement) and Circle accept exactly the planes of
    trajectories.PLANES, and a circle in each moves along that plane's two axes only."""
    assert validation.PLANES is trajectories.PLANES
    for plane in ("xy", "yx", "xz", "zx", "yz", "zy", "xx", "zz", "xw"):
        accepted = plane in trajectories.PLANES
        try:
            validation.check_plane("plane", plane, "xyz")
        except lc.ParameterError:
            checked = False
        else:
            checked = True
        assert checked == accepted, plane
        if not accepted:
            with pytest.raises(lc.ParameterError, match=f"plane='{plane}'"):
                lc.Circle((0.0, 0.0, 0.0), 0.1, 1.0, plane=plane)
            continue
        x, _ = lc.Circle((0.0, 0.0, 0.0), 0.1, 1.0, plane=plane, ramp=0.0).sample(
            np.linspace(0.0, 1.0, 9))
        moving = {"xyz"[a] for a in range(3) if np.ptp(x[:, a]) > 1e-9}
        assert moving == set(plane)
        # the first letter is the circle's first direction: at θ = 0 the tip is along it
        assert x[0, "xyz".index(plane[0])] == pytest.approx(0.1)
    assert len(trajectories.PLANES) == 6


def test_a_plane_that_is_not_a_string_is_refused_by_name():
    with pytest.raises(lc.ParameterError, match=r"path\.plane=\['x', 'y'\]: expected one of"):
        validation.check_plane("path.plane", ["x", "y"], "xyz")
    with pytest.raises(lc.ParameterError, match=r"plane=\['x', 'y'\]: expected one of"):
        lc.Circle((0.0, 0.0, 0.0), 0.1, 1.0, plane=["x", "y"])
