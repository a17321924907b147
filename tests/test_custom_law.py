"""The laws of examples/custom_law.py, written on the public PythonLaw API, are the compiled
laws: the same C_f and every voltage sample to 1e-12 on short runs of the grid's cells, and
a wrong parameter shows (the check can fail)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import lcp_control as lc
from lcp_control.experiment import scenarios

pytestmark = pytest.mark.examples  # the laws and the check of examples/custom_law.py

EXAMPLE = Path(__file__).parent.parent / "examples" / "custom_law.py"
SHORT = lc.Experiment().replace({"sim.duration": 1.0})


def _example():
    spec = importlib.util.spec_from_file_location("custom_law", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


custom_law = _example()


@pytest.mark.parametrize("cell", [cell for cell, *_ in scenarios.GRID])
def test_public_api_law_is_the_compiled_law(cell):
    (row,) = custom_law.compare(SHORT, [cell])
    assert row["diverged"] is None
    assert row["C_f_difference_mm"] <= 1e-12, row
    assert row["max_voltage_difference_V"] <= 1e-12, row
    assert row["public_law"].endswith("(public API)")


def test_the_legendre_law_declares_x_and_q_only():
    run = scenarios.build_run(SHORT.with_scenario("nominal"))
    law = custom_law.public_law(run)
    assert isinstance(law, custom_law.LegendreLaw)
    assert law.feedback == ("x", "q") and law.state_size == 11
    np.testing.assert_array_equal(law.initial_state(), run.controller.initial_state())


def test_a_wrong_gamma_is_seen():
    """γ halved: the check of the example would fail on C_f and on the voltages."""
    uncertain = SHORT.with_scenario("uncertain")
    compiled = lc.simulate(uncertain)
    law = custom_law.public_law(scenarios.build_run(uncertain))
    law.gamma *= 0.5
    wrong = lc.simulate(uncertain, law=law)
    difference = abs(compiled.metrics()["C_f_mm"] - wrong.metrics()["C_f_mm"])
    assert difference > 1e-6
    assert np.max(np.abs(compiled.voltage_command - wrong.voltage_command)) > 1e-3

