"""What the agents panel, the sniffer and the console show, derived from the ACL messages of a task.

`TaskRecorder.observe` is the runtime's observer: it sees every message once, before delivery, on
the task's worker thread; the web server reads snapshots from another thread (one lock).

Agent states (JADE's RMA, extended with the Contract-Net step): waiting (before the first round),
evaluating (INFORM received, no answer yet), proposed (PROPOSE sent; stays so when rejected),
accepted (its proposal won the round), refused (REFUSE: no improving move), failed (its part is
listed as broken in the INFORM, or it refused as failed).
"""

from __future__ import annotations

import threading
import time
from collections import deque
from typing import Any

from momas.acl.message import ACLMessage, Performative
from momas.control.moves import SUPERVISOR
from momas.sniffer import message_round, record_line, sniff_record

# End is a FIPA CANCEL; the sniffer names it as the thesis did.
MESSAGE_LABELS = {
    Performative.INFORM: "INFORM", Performative.CFP: "CFP", Performative.PROPOSE: "PROPOSE",
    Performative.REFUSE: "REFUSE", Performative.ACCEPT_PROPOSAL: "ACCEPT", Performative.REJECT_PROPOSAL: "REJECT",
    Performative.CANCEL: "End", Performative.REQUEST: "REQUEST", Performative.NOT_UNDERSTOOD: "NOT-UNDERSTOOD",
    Performative.QUERY_REF: "QUERY-REF",
}
SNIFFER_ROUNDS = 5_000  # rounds of messages kept for the sniffer (the oldest are dropped): ~25 MB
LOG_EVERY_ROUNDS = 100


class AgentView:
    """One contractor as the agents panel shows it."""

    __slots__ = ("name", "state", "last_move", "last_f_obj_mm", "proposals", "won")

    def __init__(self, name: str):
        self.name = name
        self.state = "waiting"
        self.last_move: str | None = None
        self.last_f_obj_mm: float | None = None
        self.proposals = 0
        self.won = 0

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "state": self.state, "last_move": self.last_move,
                "last_f_obj_mm": self.last_f_obj_mm, "proposals": self.proposals, "won": self.won}


class TaskRecorder:
    """Agent states, the message log by round, the states sent in INFORMs (with the round's target), and
    console lines. `target_mm` (world frame, mm): the target at round 0 (a moving target's start), until a
    CFP says otherwise (a moving target's CFPs carry the round's target)."""

    def __init__(self, roster: tuple[str, ...], target_mm: tuple[float, ...]):
        self._lock = threading.Lock()
        self.agents = {name: AgentView(name) for name in roster}
        self.round = 0
        self.states: list[tuple[float, ...]] = []  # state of each INFORM, in round order (round r at r - 1)
        self.errors_mm: list[float] = []
        self.targets_mm: list[tuple[float, ...]] = []  # the target of each INFORM's round (world frame)
        self._target_mm = tuple(target_mm)
        self.console: list[str] = []
        # (round, [(t_s, sniff file round, message)]): t_s when observed (s since the epoch), as momas run --sniff
        self._rounds: deque[tuple[int, list[tuple[float, int, ACLMessage]]]] = deque(maxlen=SNIFFER_ROUNDS)
        self._sniff_round = 0
        self._known_broken: tuple[str, ...] = ()

    def log(self, line: str) -> None:
        with self._lock:
            self.console.append(line)

    def observe(self, message: ACLMessage) -> None:
        """The runtime's observer: update the views from one message."""
        performative = message.performative
        content = message.content
        with self._lock:
            round_no = content.get("round", self.round)
            if performative is Performative.INFORM and message.sender == SUPERVISOR:
                self._open_round(round_no, content)  # not the system agents' INFORMs (target, obstacles)
            elif performative is Performative.CFP and "target_mm" in content:
                self._target_mm = tuple(content["target_mm"])  # the CFP follows its round's INFORM
                if self.targets_mm:
                    self.targets_mm[-1] = self._target_mm
            if not self._rounds or self._rounds[-1][0] != round_no:
                self._rounds.append((round_no, []))
            self._sniff_round = message_round(message, self._sniff_round)
            self._rounds[-1][1].append((time.time(), self._sniff_round, message))
            if performative is Performative.PROPOSE:
                agent = self.agents.get(message.sender)
                if agent is not None:
                    agent.state, agent.last_move, agent.last_f_obj_mm = "proposed", content["move"], content["f_obj_mm"]
                    agent.proposals += 1
            elif performative is Performative.REFUSE:
                agent = self.agents.get(message.sender)
                if agent is not None:
                    agent.state = "failed" if content.get("reason") == "failed" else "refused"
            elif performative is Performative.ACCEPT_PROPOSAL:
                for name in message.receivers:
                    agent = self.agents.get(name)
                    if agent is not None:
                        agent.state = "accepted"
                        agent.won += 1

    def _open_round(self, round_no: int, content: dict) -> None:
        self.round = round_no
        self.states.append(tuple(content["state"]))
        self.errors_mm.append(content["f_obj_mm"])
        self.targets_mm.append(self._target_mm)
        failed = tuple(content.get("failed", ()))
        for name in failed:
            if name not in self._known_broken:
                self.console.append(f"round {round_no}: {name} reported broken")
        self._known_broken = failed
        for name, agent in self.agents.items():
            agent.state = "failed" if name in failed else "evaluating"
        if round_no == 1 or round_no % LOG_EVERY_ROUNDS == 0:
            self.console.append(f"round {round_no}: error {content['f_obj_mm']:.4f} mm")

    def agents_snapshot(self) -> list[dict[str, Any]]:
        with self._lock:
            return [agent.to_dict() for agent in self.agents.values()]

    def console_since(self, index: int) -> list[str]:
        with self._lock:
            return self.console[index:]

    def rounds_logged(self) -> tuple[int, int]:
        """The first and last round whose messages are kept (0, 0 if none)."""
        with self._lock:
            if not self._rounds:
                return 0, 0
            return self._rounds[0][0], self._rounds[-1][0]

    def messages(self, first_round: int, last_round: int) -> list[dict[str, Any]]:
        """The messages of rounds first_round..last_round, in order, as the sniffer shows them."""
        with self._lock:
            picked = [(r, list(ms)) for r, ms in self._rounds if first_round <= r <= last_round]
        out = []
        for round_no, messages in picked:
            for _, _, m in messages:
                out.append({"round": round_no, "label": MESSAGE_LABELS[m.performative],
                            "performative": m.performative.value, "sender": m.sender,
                            "receivers": list(m.receivers), "content": _jsonable(m.content),
                            "reply_with": m.reply_with, "in_reply_to": m.in_reply_to})
        return out


    def sniff_text(self, first_round: int, last_round: int) -> str:
        """The messages of rounds first_round..last_round as the lines of `momas run --sniff`'s file."""
        with self._lock:
            picked = [list(ms) for r, ms in self._rounds if first_round <= r <= last_round]
        return "".join(record_line(sniff_record(m, sniff_round, t_s)) for ms in picked for t_s, sniff_round, m in ms)


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value
