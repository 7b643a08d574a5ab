"""The phase of the supervisor's Contract-Net round, for the runtimes that drive it."""

from __future__ import annotations

from enum import Enum


class RoundPhase(Enum):
    """Where the supervisor's current round stands (`Supervisor.phase`).

    IDLE: not started; AWAITING_TARGET: the round is open, its target asked for (a moving target:
    REQUEST sent to target localisation, no call for proposals yet); AWAITING_PROPOSALS: INFORM (and
    CFP) sent, collecting PROPOSE / REFUSE until every contractor has answered or the reply-by
    deadline passes; FINISHED: End sent, the task has its status. Between two rounds there is no
    phase a runtime can see: closing a round opens the next one (or finishes) in the same call.
    """

    IDLE = "idle"
    AWAITING_TARGET = "awaiting-target"
    AWAITING_PROPOSALS = "awaiting-proposals"
    FINISHED = "finished"

    @property
    def open(self) -> bool:
        """A round is open: answers (or the target) are awaited, the deadline runs."""
        return self is RoundPhase.AWAITING_TARGET or self is RoundPhase.AWAITING_PROPOSALS
