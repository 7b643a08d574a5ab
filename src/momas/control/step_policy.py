"""Footstep policies: how the supervisor sizes the agents' virtual moves, round by round.

- `fixed` (the thesis): the footsteps given at the start, for the whole task. The INFORM carries no
  steps; each agent uses the ones it was built with.
- `halving`: when no agent can improve, every footstep is halved (down to the minimum steps) and a
  new round starts; the task stalls only when the smallest steps cannot improve.
- `fuzzy`: a fuzzy rule base (simpful, Mamdani inference) chooses each agent's step every round
  from the current error and that agent's recent progress (how much its last proposal would have
  lowered f_obj); a round in which nobody improves shrinks every step, as halving does.
- `adaptive`: Rprop-like step adaptation per agent and per kind of move (joint, base translation,
  base rotation): an agent that proposes the same move as in its previous proposal of that kind
  grows that step (x GROW_FACTOR), one that proposes the opposite move halves it, one that REFUSEs
  for lack of an improving move halves its steps; a round in which nobody improves halves every
  step, as halving does. The steps grow back after a target moves away, which halving cannot do.
- `exact`: no footsteps: each agent proposes the exact minimiser of f_obj along its own coordinate
  (control/best_move.py), at most MAX_MOVE per round, the size in its PROPOSE's "step"; the CFP
  says so (`"moves": "exact"`, `"max_move"`). One proposal accepted per round, as in the thesis.
- `composed`: the exact proposals, carrying the agents' Jacobian columns (`"columns": true` in the
  CFP), and rounds that may accept several of them: the supervisor composes a damped least-squares
  move over the proposers' columns and accepts it when the forward model shows it improves more than
  the best single proposal (control/composition.py).

An adaptive policy puts the current steps in the INFORM content, as `"steps": {agent: [joint_rad,
base_translation_mm, base_rotation_rad]}`, so that agents in other processes learn them from the
message. Units: joint and rotation steps in rad, translation in mm.
"""

from __future__ import annotations

import functools
import math
import threading
from collections.abc import Callable
from dataclasses import replace

from momas.acl.message import ACLMessage, Performative
from momas.control.moves import Footsteps
from momas.control.round_extension import RoundExtension

# The exact moves' largest move per round: joint (rad), translation (mm; prismatic joints too), rotation (rad).
# Measured (composed, 300 random RobuTER targets, base free): 1.5 rad, 5000 mm, 1.5 rad take a median 7
# rounds, 2,950 in all, where 1 rad, 2000 mm, 1 rad took 8 and 4,726. A bracket of twice 1.5 rad is
# shorter than a half turn: f_obj along it stays unimodal for the golden-section search (best_move.py).
MAX_MOVE = Footsteps(1.5, 5000.0, 1.5)
FUZZY_SUBDIVISIONS = 100  # samples of the output universe for the centroid
_SCALE_CACHE: dict[tuple[float, float], float] = {}
_INFERENCE_LOCK = threading.Lock()


def scaled_steps(steps: Footsteps, factor: float, low: Footsteps, high: Footsteps) -> Footsteps:
    """`steps` times `factor`, each step clamped to [low, high]."""
    return Footsteps(min(max(steps.joint_rad * factor, low.joint_rad), high.joint_rad),
                     min(max(steps.base_translation_mm * factor, low.base_translation_mm), high.base_translation_mm),
                     min(max(steps.base_rotation_rad * factor, low.base_rotation_rad), high.base_rotation_rad),
                     steps.prismatic_joints)


def at_minimum(steps: Footsteps, minimum: Footsteps) -> bool:
    return (steps.joint_rad <= minimum.joint_rad and steps.base_translation_mm <= minimum.base_translation_mm
            and steps.base_rotation_rad <= minimum.base_rotation_rad)


class StepPolicy(RoundExtension):
    """The fixed policy, and the interface of the others (a part of the supervisor:
    control/round_extension.py).

    `content()` is what an adaptive policy's `add_inform_terms` puts in the INFORM (the fixed policy
    has no such hook: the agents keep their own steps); `steps_of(agent)` the steps the virtual robot
    executes an accepted move with; `after_round(answers, f_obj_mm, improved)` (a policy whose steps
    change: the fixed and exact policies have none) updates the steps once a round is decided and
    returns True when a round without improvement is worth repeating with the new steps.
    """

    name = "fixed"
    help = "fixed footsteps (the thesis)"  # the schema's words for it (control/step_policies.py)
    exact = False  # the agents size their own moves (no footsteps)

    def __init__(self, initial: Footsteps, minimum: Footsteps, roster: tuple[str, ...]):
        self.initial = initial
        self.minimum = minimum
        self.roster = roster
        self.reset()

    def reset(self) -> None:
        """Back to the initial steps (after an escape)."""
        self._steps = {name: self.initial for name in self.roster}
        self._content = None

    def content(self) -> dict[str, list[float]]:
        """The current steps per agent, as the INFORM carries them (see the module docstring)."""
        if self._content is None:
            self._content = {name: [s.joint_rad, s.base_translation_mm, s.base_rotation_rad]
                             for name, s in self._steps.items()}
        return self._content

    def steps_of(self, agent: str) -> Footsteps:
        return self._steps[agent]

    def move_steps(self, proposal: ACLMessage) -> Footsteps:
        """The steps an accepted `proposal` is executed with (its agent's current steps)."""
        return self._steps[proposal.sender]

    def cfp_terms(self) -> dict:
        """What the CFP carries for this policy: nothing (the thesis's CFP)."""
        return {}

    # after_round(answers, f_obj_mm, improved) -> bool: a policy whose steps change sets them once a
    # round is decided, and says whether a round without improvement is worth repeating; None for
    # one whose steps do not change (the fixed and the exact policies: the supervisor calls nothing).
    after_round: Callable[[dict[str, ACLMessage], float, bool], bool] | None = None


class AdaptingPolicy(StepPolicy):
    """A policy whose steps change during the task: the INFORM carries them."""

    def add_inform_terms(self, content: dict, round_no: int) -> None:
        content["steps"] = self.content()


class HalvingPolicy(AdaptingPolicy):
    """Halve every step when no agent can improve, down to the minimum steps."""

    name = "halving"
    help = "halving when no agent improves"

    def after_round(self, answers, f_obj_mm, improved):
        if improved:
            return False
        current = self._steps[self.roster[0]]
        if at_minimum(current, self.minimum):
            return False
        halved = scaled_steps(current, 0.5, self.minimum, self.initial)
        self._steps = {name: halved for name in self.roster}
        self._content = None
        return True


class FuzzyPolicy(AdaptingPolicy):
    """Each agent's step scaled every round by a fuzzy rule base (simpful, Mamdani inference).

    Inputs: `error` = log10 of the current f_obj (mm), in [-3, 4]; `progress` = the agent's recent
    success, an exponential average (weight 1/2 per round) of 1 for an improving PROPOSE and 0 for
    a REFUSE, in [0, 1]. Output: `scale`, the factor applied to the agent's step, in [0.25, 2];
    steps stay within [minimum, initial]. An agent that keeps finding improving moves takes longer
    steps; one that keeps refusing takes shorter ones (the idea of Rprop's step adaptation, with
    fuzzy rules instead of fixed factors).
    """

    name = "fuzzy"
    help = "fuzzy per agent"

    def reset(self) -> None:
        super().reset()
        self._progress = {name: 0.5 for name in self.roster}

    def scale(self, error_mm: float, progress: float) -> float:
        """The rule base's step factor for an error (mm) and a recent success rate in [0, 1]."""
        error = min(max(math.log10(max(error_mm, 1e-3)), -3.0), 4.0)
        # The inference is smooth and costs a few ms: memoise it (for the process) on a grid of
        # 0.1 decade x 1/16 of progress.
        cell = (round(error * 10.0) / 10.0, round(min(max(progress, 0.0), 1.0) * 16.0) / 16.0)
        factor = _SCALE_CACHE.get(cell)
        if factor is None:
            with _INFERENCE_LOCK:  # one rule base for the process; tasks may run in threads (web app)
                system = _fuzzy_system()
                system.set_variable("error", cell[0])
                system.set_variable("progress", cell[1])
                factor = _SCALE_CACHE[cell] = float(
                    system.Mamdani_inference(["scale"], subdivisions=FUZZY_SUBDIVISIONS)["scale"])
        return factor

    def after_round(self, answers, f_obj_mm, improved):
        if not improved and all(at_minimum(s, self.minimum) for s in self._steps.values()):
            return False
        new = {}
        for name, steps in self._steps.items():
            answer = answers.get(name)
            success = 1.0 if answer is not None and answer.performative is Performative.PROPOSE else 0.0
            progress = self._progress[name] = 0.5 * self._progress[name] + 0.5 * success
            factor = self.scale(f_obj_mm, progress) if improved else 0.5
            new[name] = scaled_steps(steps, factor, self.minimum, self.initial)
        self._steps = new
        self._content = None
        return not improved


GROW_FACTOR = 1.5  # Rprop's eta+ is 1.2; 1.5 regains a factor of 100 in about 11 proposals
SHRINK_FACTOR = 0.5  # Rprop's eta-
# The Footsteps field a move is made with (a joint agent's moves: its joint step, scaled whole).
_MOVE_STEP = {"MoveUp": None, "MoveDown": None, "Forward": "base_translation_mm", "Backward": "base_translation_mm",
              "TurnRight": "base_rotation_rad", "TurnLeft": "base_rotation_rad"}


class AdaptivePolicy(AdaptingPolicy):
    """Rprop-like steps: grow on a repeated proposal, halve on a reversal or a refusal.

    Rprop (Riedmiller and Braun, 1993) adapts each coordinate's step from the sign of its partial
    derivative: the same sign as last time grows the step, a change of sign shrinks it. Here an
    agent's proposed move is that sign for its coordinate: per agent and per step (a joint agent's
    step; the base's translation and rotation steps apart), the last proposed move is remembered,
    and the same move proposed again (accepted or not) multiplies that step by GROW_FACTOR, the
    opposite one by SHRINK_FACTOR. An agent that REFUSEs for lack of an improving move has all its
    steps multiplied by SHRINK_FACTOR (its step overshoots the best value of its coordinate). A
    round without improvement halves every step and is repeated, until all are at the minimum.
    Steps stay within [minimum, initial].
    """

    name = "adaptive"
    help = "adaptive (Rprop-like per agent: grow on repeated wins, halve on reversals)"

    def reset(self) -> None:
        super().reset()
        self._last_move: dict[tuple[str, str | None], str] = {}  # (agent, step field): its last proposed move

    def after_round(self, answers, f_obj_mm, improved):
        steps, low, high = self._steps, self.minimum, self.initial
        if not improved:
            if all(at_minimum(s, low) for s in steps.values()):
                return False
            self._steps = {name: scaled_steps(s, SHRINK_FACTOR, low, high) for name, s in steps.items()}
            self._content = None
            return True
        new = dict(steps)
        for name, answer in answers.items():
            if answer.performative is Performative.PROPOSE:  # accepted or not
                move = answer.content["move"]
                field = _MOVE_STEP[move]
                last = self._last_move.get((name, field))
                if last is not None:
                    factor = GROW_FACTOR if last == move else SHRINK_FACTOR
                    new[name] = (scaled_steps(steps[name], factor, low, high) if field is None
                                 else _scaled_field(steps[name], field, factor, low, high))
                self._last_move[(name, field)] = move
            elif answer.performative is Performative.REFUSE and answer.content.get("reason") == "no-improvement":
                new[name] = scaled_steps(steps[name], SHRINK_FACTOR, low, high)
        self._steps = new
        self._content = None
        return False


class ExactPolicy(StepPolicy):
    """No footsteps: every proposal carries its own size (the exact minimiser along the agent's coordinate)."""

    name = "exact"
    help = "exact (each agent proposes the exact best move along its own coordinate)"
    exact = True
    columns = False

    def move_steps(self, proposal):
        return sized(proposal.content["step"], self.initial.prismatic_joints)

    def cfp_terms(self):
        terms = {"moves": "exact", "max_move": [MAX_MOVE.joint_rad, MAX_MOVE.base_translation_mm,
                                                MAX_MOVE.base_rotation_rad]}
        if self.columns:
            terms["columns"] = True
        return terms


class ComposedPolicy(ExactPolicy):
    """The exact proposals with the agents' Jacobian columns, for the composed rounds (control/composition.py)."""

    name = "composed"
    help = "composed (exact proposals, and rounds that may accept a damped least-squares move of several agents)"
    columns = True


def sized(size: float, prismatic_joints: frozenset[int]) -> Footsteps:
    """Footsteps that move any coordinate by `size` (rad or mm): one proposal's exact move."""
    return Footsteps(size, size, size, prismatic_joints)


def _scaled_field(steps: Footsteps, field: str, factor: float, low: Footsteps, high: Footsteps) -> Footsteps:
    """`steps` with the one step `field` times `factor`, clamped to [low, high]."""
    value = min(max(getattr(steps, field) * factor, getattr(low, field)), getattr(high, field))
    return replace(steps, **{field: value})


@functools.cache
def _fuzzy_system():
    """The rule base, built once per process on the first inference (it takes longer than a run)."""
    import simpful as sf

    system = sf.FuzzySystem(show_banner=False, verbose=False)
    system.add_linguistic_variable("error", sf.LinguisticVariable([
        sf.FuzzySet(function=sf.Trapezoidal_MF(-3, -3, -2, 0), term="small"),
        sf.FuzzySet(function=sf.Triangular_MF(-1, 0.5, 2), term="medium"),
        sf.FuzzySet(function=sf.Trapezoidal_MF(1, 2.5, 4, 4), term="large"),
    ], universe_of_discourse=[-3, 4]))
    system.add_linguistic_variable("progress", sf.LinguisticVariable([
        sf.FuzzySet(function=sf.Trapezoidal_MF(0, 0, 0.2, 0.45), term="none"),
        sf.FuzzySet(function=sf.Triangular_MF(0.25, 0.5, 0.75), term="some"),
        sf.FuzzySet(function=sf.Trapezoidal_MF(0.55, 0.8, 1, 1), term="good"),
    ], universe_of_discourse=[0, 1]))
    system.add_linguistic_variable("scale", sf.LinguisticVariable([
        sf.FuzzySet(function=sf.Triangular_MF(0.25, 0.25, 0.6), term="shrink"),
        sf.FuzzySet(function=sf.Triangular_MF(0.6, 1.0, 1.4), term="keep"),
        sf.FuzzySet(function=sf.Triangular_MF(1.2, 2.0, 2.0), term="grow"),
    ], universe_of_discourse=[0.25, 2.0]))
    system.add_rules([
        "IF (progress IS none) THEN (scale IS shrink)",
        "IF (progress IS some) THEN (scale IS keep)",
        "IF (progress IS good) AND (error IS small) THEN (scale IS keep)",
        "IF (progress IS good) AND (NOT (error IS small)) THEN (scale IS grow)",
    ])
    return system
