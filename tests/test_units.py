"""Every number in a result file says its unit: by its key's suffix, or in the file's table."""

from __future__ import annotations

import json

import pytest
from unit_keys import missing_units

from lcp_control.cli.bench import main
from lcp_control.core.units import UNITS, unit_of


@pytest.mark.parametrize("options", [
    ["--ensemble"],  # the six-cell grid, the chaotic cell with its ensemble
    ["--set", "sensing.i.noise=0.01", "--set", "sampling.rate=500",
     "--set", "plant.disturbance=step:0.1@0.1", "--set", "plant.payload.mass=0.2",
     "--set", "plant.payload.time=0.1", "--scenarios", "conventional", "uncertain"],
    ["--monte-carlo", "2", "--vary", "mass=10%", "--scenarios", "nominal", "conventional"],
])
def test_every_number_of_results_json_has_a_unit(tmp_path, capsys, options):
    code = main(["--sizes", "11", "--duration", "0.1", "--out", str(tmp_path), *options])
    assert code == 0, capsys.readouterr().err
    document = json.loads((tmp_path / "results.json").read_text())
    assert not missing_units(document), "numbers without a unit"
    assert document["units"]["keys"] == UNITS


def test_the_metrics_keys_carry_their_units():
    assert unit_of("C_f_mm") == "mm" and unit_of("final_error_mm") == "mm"
    assert unit_of("rms_m") == "m" and unit_of("ise_m2s") == "m2s" and unit_of("iae_ms") == "ms"
    assert unit_of("voltage_variation_V_per_s") == "V_per_s" and unit_of("C_f") is None
