"""Escaping local minima: random restarts of the working parts, keeping the best state seen.

When the smallest footsteps cannot improve and the target is not reached, the supervisor (with
`escapes` > 0) records the state as a candidate minimum and restarts the descent from a perturbed
configuration: every working joint drawn uniformly within its limits and, if the base works, a
random heading (the base keeps its position). Broken parts keep their values. When the escapes are
used up, the supervisor backtracks to the best minimum it found. The perturbation is drawn from a
seeded generator: the same task and seed give the same run.

A descent that crawls counts as stopped too: when f_obj has fallen by less than
(1 - STAGNATION_RATIO) over the last STAGNATION_ROUNDS rounds (a narrow valley or the slope of a
joint limit, where every accepted move gains almost nothing), the supervisor escapes as from a
stall. (At 5 % per 1,000 rounds, a descent would need some 90,000 rounds per factor 100.)
"""

from __future__ import annotations

import math
import random

from momas.control.moves import BASE_AGENT, joint_agent_name
from momas.robot.model import RobotModel

STAGNATION_ROUNDS = 1000
STAGNATION_RATIO = 0.95  # f_obj must fall below this fraction of its value STAGNATION_ROUNDS rounds earlier


def perturbed_key(key: tuple[float, ...], model: RobotModel, broken: set[str],
                  rng: random.Random) -> tuple[float, ...]:
    """A restart configuration (state key; see module docstring) from `key`."""
    theta = key[2] if BASE_AGENT in broken else rng.uniform(-math.pi, math.pi)
    joints = [q if joint_agent_name(j) in broken else rng.uniform(spec.lower, spec.upper)
              for j, (q, spec) in enumerate(zip(key[3:], model.joints))]
    return (key[0], key[1], theta, *joints)
