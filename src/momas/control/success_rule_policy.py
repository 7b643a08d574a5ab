"""The `success-rule` step policy: Rechenberg's one-fifth success rule of the evolution strategies,
in its per-step form sigma <- sigma * exp((s - 1/5) / DAMPING) (s = 1 for a success, 0 otherwise),
on every footstep at once. A round in which a move is accepted is a success: every step is
multiplied by exp(0.8 / DAMPING); a round without one, by exp(-0.2 / DAMPING), and repeated with
the smaller steps. The steps stay put when one round in five
succeeds, grow when more do (far from the target), shrink when fewer do (near it); they stay within
[--min-steps, --steps], and the task stalls only when the smallest steps cannot improve. The INFORM
carries the steps, as for every policy whose steps change (control/step_policy.py). Units: joint
and rotation steps in rad, translation in mm.
"""

from __future__ import annotations

import math

from momas.control.step_policy import AdaptingPolicy, at_minimum, scaled_steps

DAMPING = 1.0
GROWTH = math.exp(0.8 / DAMPING)  # after a round with a move
SHRINK = math.exp(-0.2 / DAMPING)  # after a round without one: four of these undo one growth


class SuccessRulePolicy(AdaptingPolicy):
    """Every step times GROWTH after a round with a move, times SHRINK after one without."""

    name = "success-rule"
    help = "success-rule (the one-fifth success rule: all steps grow after a round with a move, shrink after one without)"

    def after_round(self, answers, f_obj_mm, improved):
        steps = self._steps
        if not improved and all(at_minimum(s, self.minimum) for s in steps.values()):
            return False
        factor = GROWTH if improved else SHRINK
        self._steps = {name: scaled_steps(s, factor, self.minimum, self.initial) for name, s in steps.items()}
        self._content = None
        return not improved
