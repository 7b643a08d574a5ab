"""The five validation scenarios of the thesis (docs/spec.md section 5), shipped as YAML files."""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources

from momas.input_files import load_yaml

THESIS_SCENARIOS = (1, 2, 3, 4, 5)


@dataclass(frozen=True)
class Scenario:
    """A thesis scenario in surface units: target (mm), base (x_mm, y_mm, theta), joints (deg)."""

    number: int
    target_mm: tuple[float, float, float]
    base: tuple[float, float, float]
    joints_deg: tuple[float, ...]


def thesis_scenario(number: int) -> Scenario:
    """Scenario `number` (1..5)."""
    if number not in THESIS_SCENARIOS:
        raise KeyError(number)
    data = load_yaml(resources.files(__name__).joinpath(f"scenario{number}.yaml").read_text(), f"scenario{number}.yaml")
    base = data["base"]
    return Scenario(
        number=int(data["scenario"]),
        target_mm=tuple(float(v) for v in data["target_mm"]),
        base=(float(base["x_mm"]), float(base["y_mm"]), float(base["theta"])),
        joints_deg=tuple(float(v) for v in data["joints_q"]),
    )
