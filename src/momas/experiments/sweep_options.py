"""The options of a sweep that a user chooses: the mode, the scenarios, the fault cases, the values
tried for each footstep and the step policy.

One list (`SWEEP_CHOICES`) that `momas sweep` makes these options from (name, help, default,
allowed values) and the web app its sweep form and request body (GET /api/sweeps/options); the web
app then runs `momas sweep` with `sweep_argv(values)`, so both check the same values the same way.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from momas.control.step_policies import STEP_POLICIES
from momas.experiments.fault_cases import FAULT_CASES, FAULT_KEYS, fault_keys_help
from momas.experiments.vary import check_vary, vary_argv
from momas.schema import COMPAT_MODES, properties
from momas.scenarios import THESIS_SCENARIOS

DEFAULT_STEP_VALUES = (1.0, 5.0, 10.0)
MAX_STEP_VALUES = 5  # values per footstep: at most 5^3 = 125 triples per target and fault case
MAX_STEP_VALUE = 1000.0  # deg (joint, rotation) or mm (translation)


@dataclass(frozen=True)
class SweepChoice:
    """name: the web body's field; title: how a form names it; option: the `momas sweep` option;
    help: what it does; default:
    its value when not given; choices: the allowed values (of each item when `many`), None: any
    number in (0, MAX_STEP_VALUE]; labels: how a form names each choice; many: a list (comma-separated
    on the command line)."""

    name: str
    title: str
    option: str
    help: str
    default: Any
    choices: tuple | None
    labels: tuple[str, ...] | None
    many: bool

    def as_json(self) -> dict[str, Any]:
        return {"name": self.name, "title": self.title, "option": self.option, "help": self.help,
                "default": list(self.default) if self.many else self.default,
                "choices": None if self.choices is None else list(self.choices),
                "labels": None if self.labels is None else list(self.labels), "many": self.many}


SWEEP_CHOICES = (
    SweepChoice("compat", "mode", "--compat",
                "thesis: reproduce the original program (docs/spec.md section 8); not given: normal mode",
                None, (None, *COMPAT_MODES), ("normal", *COMPAT_MODES), False),
    SweepChoice("scenarios", "scenarios", "--scenarios", "thesis scenarios, e.g. 1-5 or 1,3; default 1-5",
                THESIS_SCENARIOS, THESIS_SCENARIOS, tuple(f"scenario {s}" for s in THESIS_SCENARIOS), True),
    SweepChoice("faults", "fault cases", "--faults", f"fault cases among {fault_keys_help()}; default all three",
                FAULT_KEYS, FAULT_KEYS, tuple(case.title for case in FAULT_CASES), True),
    SweepChoice("steps_set", "footstep values", "--steps-set",
                "values tried for each footstep (joint deg, translation mm, rotation deg), "
                f"at most {MAX_STEP_VALUES}; default 1,5,10", DEFAULT_STEP_VALUES, None, None, True),
    SweepChoice("step_policy", "step policy", "--step-policy",
                f"{properties()['step_policy']['description']}; default fixed", "fixed", STEP_POLICIES,
                STEP_POLICIES, False),
)
CHOICES: Mapping[str, SweepChoice] = {choice.name: choice for choice in SWEEP_CHOICES}


def sweep_argv(values: Mapping[str, Any]) -> list[str]:
    """The `momas sweep` options that give `values` ({choice name: value}; a name missing or None:
    the default, left out; "vary": {field: [values]}, the --vary options)."""
    argv = vary_argv(check_vary((values.get("vary") or {}).items()))
    for choice in SWEEP_CHOICES:
        value = values.get(choice.name)
        if value is None:
            continue
        text = ",".join(f"{v:g}" if isinstance(v, float) else str(v) for v in value) if choice.many else str(value)
        argv += [choice.option, text]
    return argv
