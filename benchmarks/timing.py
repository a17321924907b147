"""How the study benchmarks time a command: run it as a user would, read its results.json.

Imported by the scripts next to it (``python benchmarks/<script>.py`` puts this folder on the
path).
"""

from __future__ import annotations

import json
import statistics
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path


@dataclass
class Timing:
    """Wall times [s] of the whole command and of the study inside it (``study_wall_s``), the
    last run's results.json and what it printed."""

    commands: list[float]
    studies: list[float]
    document: dict
    printed: str

    @property
    def command(self) -> float:
        return statistics.median(self.commands)

    @property
    def study(self) -> float:
        return statistics.median(self.studies)


def time_command(command: list[str], out: Path, repeat: int = 1) -> Timing:
    """Run ``command`` ``repeat`` times; it writes its study into ``out``."""
    commands, studies, printed = [], [], ""
    for _ in range(repeat):
        start = time.perf_counter()
        printed = subprocess.run(command, check=True, capture_output=True, text=True).stdout
        commands.append(time.perf_counter() - start)
        document = json.loads((Path(out) / "results.json").read_text())
        studies.append(document["study_wall_s"])
    return Timing(commands, studies, document, printed)
