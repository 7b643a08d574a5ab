"""The registry of the step policies (control/step_policy.py: the interface and the thesis's
fixed policy, and the others): the names the schema, the CLI, the web form, `momas evaluate` and
the sweep offer, each policy's words in the schema's help, and the policy a task gets.

Adding a policy: its module (a StepPolicy subclass with `name` and `help`), its line in
`_POLICIES`, its test and its doc page (docs/extending.md: a worked example).
"""

from __future__ import annotations

from momas.control.moves import Footsteps
from momas.control.step_policy import (AdaptingPolicy, AdaptivePolicy, ComposedPolicy, ExactPolicy, FuzzyPolicy,
                                       HalvingPolicy, StepPolicy)
from momas.control.success_rule_policy import SuccessRulePolicy

_POLICIES: tuple[type[StepPolicy], ...] = (StepPolicy, HalvingPolicy, FuzzyPolicy, AdaptivePolicy, SuccessRulePolicy,
                                           ExactPolicy, ComposedPolicy)
_BY_NAME = {policy.name: policy for policy in _POLICIES}
STEP_POLICIES = tuple(_BY_NAME)
EXACT_POLICIES = tuple(policy.name for policy in _POLICIES if policy.exact)  # the agents size their own moves
ADAPTING_POLICIES = tuple(policy.name for policy in _POLICIES if issubclass(policy, AdaptingPolicy))  # --min-steps


def policies_help() -> str:
    """The policies in the schema's words: "a, b, ..., or z"."""
    words = [policy.help for policy in _POLICIES]
    return f"{', '.join(words[:-1])}, or {words[-1]}"


def step_policy(name: str, initial: Footsteps, minimum: Footsteps, roster: tuple[str, ...]) -> StepPolicy:
    """The policy called `name` (one of STEP_POLICIES) for a task with these steps and contractors."""
    return _BY_NAME[name](initial, minimum, roster)
