"""Moving targets: a trajectory gives the target (world frame, mm) of every Contract-Net round.

Kinds (parameters in mm, rounds; `speed` in mm per round):
- `line`:   centre + speed * r * direction (direction normalised);
- `circle`: a horizontal circle of `radius` around `centre`, run at `speed` along the circle;
- `sine`:   advancing along x at `speed`, height centre_z + amplitude * sin(2 pi r / period);
- `zigzag`: advancing along x at `speed`, y going back and forth by +-amplitude (a triangle wave of
  `period` rounds).
`rounds` is the length of the run. Round 0 is the start.

Ranges (momas.limits): centre, radius, amplitude, speed and the direction's components within
+-MAX_LENGTH_MM; period (rounds, a number) and rounds (an integer) in 1..MAX_ROUNDS.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from momas.errors import InvalidInput, must_be, shown
from momas.limits import MAX_LENGTH_MM, MAX_ROUNDS

TRAJECTORY_KINDS = ("line", "zigzag", "circle", "sine")
DEFAULTS = {"centre": None, "radius": 200.0, "amplitude": 100.0, "period": 100.0, "speed": 2.0,
            "direction": (1.0, 0.0, 0.0), "rounds": 300}


@dataclass(frozen=True)
class Trajectory:
    """A target moving by `kind` (one of TRAJECTORY_KINDS); see the module docstring for units."""

    kind: str
    centre_mm: tuple[float, float, float]
    radius_mm: float = DEFAULTS["radius"]
    amplitude_mm: float = DEFAULTS["amplitude"]
    period_rounds: float = DEFAULTS["period"]
    speed_mm_per_round: float = DEFAULTS["speed"]
    direction: tuple[float, float, float] = DEFAULTS["direction"]
    rounds: int = DEFAULTS["rounds"]

    def target_mm(self, round_no: int) -> tuple[float, float, float]:
        """The target at round `round_no` (world frame, mm)."""
        cx, cy, cz = self.centre_mm
        travel = self.speed_mm_per_round * round_no
        if self.kind == "line":
            dx, dy, dz = self.direction
            return cx + travel * dx, cy + travel * dy, cz + travel * dz
        if self.kind == "circle":
            angle = travel / self.radius_mm
            return cx + self.radius_mm * math.cos(angle), cy + self.radius_mm * math.sin(angle), cz
        phase = round_no / self.period_rounds
        if self.kind == "sine":
            return cx + travel, cy, cz + self.amplitude_mm * math.sin(2.0 * math.pi * phase)
        shifted = phase + 0.25  # so that the zigzag starts at 0, going up
        triangle = 4.0 * abs(shifted - math.floor(shifted + 0.5)) - 1.0  # -1 .. 1, period 1
        return cx + travel, cy + self.amplitude_mm * triangle, cz


def parse_trajectory(kind: str, params: dict, default_centre_mm: tuple[float, float, float] | None) -> Trajectory:
    """A `Trajectory` from a kind and key=value parameters (surface names); errors name the key."""
    if kind not in TRAJECTORY_KINDS:
        raise must_be("trajectory", f"one of {', '.join(TRAJECTORY_KINDS)}", f"{kind!r}")
    unknown = sorted(set(params) - set(DEFAULTS))
    if unknown:
        raise InvalidInput("trajectory_params", f"unknown key {unknown[0]!r} (allowed: {', '.join(DEFAULTS)})")
    values = {**DEFAULTS, **params}
    centre = values["centre"] if values["centre"] is not None else default_centre_mm
    if centre is None:
        raise InvalidInput("trajectory_params", "centre: give centre=X,Y,Z (mm) or a target")
    centre = _vector("centre", centre)
    direction = _vector("direction", values["direction"])
    norm = math.sqrt(sum(v * v for v in direction))
    if norm == 0:
        raise InvalidInput("trajectory_params", "direction: must not be the zero vector")
    if _number("radius", values["radius"]) <= 0:
        raise InvalidInput("trajectory_params", f"radius: must be a number in (0, {MAX_LENGTH_MM:.0f}] (mm), "
                           f"got {values['radius']!r}")
    rounds = values["rounds"]
    if isinstance(rounds, float) and rounds.is_integer():
        rounds = int(rounds)
    if isinstance(rounds, bool) or not isinstance(rounds, int) or not 1 <= rounds <= MAX_ROUNDS:
        raise InvalidInput("trajectory_params", f"rounds: must be an integer in 1..{MAX_ROUNDS}, got {shown(rounds)}")
    return Trajectory(kind, centre, _number("radius", values["radius"]), _number("amplitude", values["amplitude"]),
                      _number("period", values["period"], 1.0, MAX_ROUNDS, "rounds"), _number("speed", values["speed"]),
                      tuple(v / norm for v in direction), rounds)  # type: ignore[arg-type]


def _number(key: str, value, low: float = -MAX_LENGTH_MM, high: float = MAX_LENGTH_MM, unit: str = "mm") -> float:
    """`value` as a float, if it is a finite number in low..high (InvalidInput naming `key` otherwise)."""
    if (isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value)
            or not low <= value <= high):
        raise InvalidInput("trajectory_params", f"{key}: must be a finite number in {low:g}..{high:g} ({unit}), "
                           f"got {shown(value)}")
    return float(value)



def _vector(key: str, value) -> tuple[float, float, float]:
    if isinstance(value, str):
        try:
            value = [float(v) for v in value.split(",")]
        except ValueError:
            raise InvalidInput("trajectory_params", f"{key}: expected X,Y,Z numbers, got {value!r}") from None
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise InvalidInput("trajectory_params", f"{key}: expected three numbers X,Y,Z, got {value!r}")
    return tuple(_number(key, v) for v in value)  # type: ignore[return-value]


def parse_params_text(items: list[str]) -> dict:
    """`["radius=200", "centre=0,0,900"]` -> {"radius": 200.0, "centre": "0,0,900"} (CLI form)."""
    params: dict = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise InvalidInput("trajectory_params", f"expected key=value, got {item!r}")
        try:
            params[key] = float(value) if value.isascii() else value  # float() reads any script's digits
        except ValueError:
            params[key] = value
    return params
