"""The sniffer: every ACL message of a run as JSON lines, and a text view of the exchange.

`momas run --sniff PATH` writes one JSON object per message, in the order the supervisor's side saw
them (direct runtime: before delivery; spade runtime: when sent or received by the supervisor):

    {"t_s": 1765620000.123456, "sender": "supervisor", "receivers": ["joint1", ...],
     "performative": "inform", "conversation_id": "task-...", "reply_with": "round-1",
     "in_reply_to": null, "round": 1, "content": {...}}

t_s: wall-clock time (s since the Unix epoch); performative: FIPA name; round: the Contract-Net
round the message belongs to (from its content; the End message takes the round before it);
content: the message's JSON content. `momas sniff PATH [--rounds A-B]` prints the sequence like
JADE's Sniffer: one lifeline per agent, one arrow per message.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from momas.acl.message import ACLMessage
from momas.errors import InvalidInput
from momas.input_files import read_text_file
from momas.io_atomic import AtomicFile, check_output_path, output_error, sweep_stale_temp_files


class SniffLog:
    """An observer that appends each message to a JSON-lines file; the file appears at `close()`
    (written whole through a temporary file), or not at all if the run fails (`discard()`). A path
    that cannot be written, or a write that fails (a full disk), is InvalidInput("sniff", "...")."""

    def __init__(self, path: str | Path):
        check_output_path("sniff", path)
        self.path = Path(path)
        sweep_stale_temp_files(self.path.resolve().parent, self.path.name)
        try:
            self._out = AtomicFile(self.path)
        except OSError as exc:
            raise output_error("sniff", path, exc) from None
        self._round = 0
        self.count = 0

    def __call__(self, message: ACLMessage) -> None:
        self._round = message_round(message, self._round)
        try:
            self._out.file.write(record_line(sniff_record(message, self._round, time.time())))
        except OSError as exc:
            raise output_error("sniff", self.path, exc) from None
        self.count += 1

    def close(self) -> None:
        try:
            self._out.commit()
        except OSError as exc:
            raise output_error("sniff", self.path, exc) from None

    def discard(self) -> None:
        self._out.discard()


def message_round(message: ACLMessage, previous_round: int) -> int:
    """The round a message belongs to: its content's, else the round of the message before it."""
    return message.content.get("round", previous_round)


def sniff_record(message: ACLMessage, round_no: int, t_s: float) -> dict[str, Any]:
    """The sniff file's record of `message` (the fields of the module's docstring); t_s in s since the epoch."""
    return {"t_s": t_s, "sender": message.sender, "receivers": list(message.receivers),
            "performative": message.performative.value, "conversation_id": message.conversation_id,
            "reply_with": message.reply_with, "in_reply_to": message.in_reply_to,
            "round": round_no, "content": message.content}


def record_line(record: dict[str, Any]) -> str:
    """One line of a sniff file (compact JSON and a newline): `momas run --sniff` and the web app's save."""
    return json.dumps(record, separators=(",", ":")) + "\n"


def read_sniff(path: str | Path) -> list[dict[str, Any]]:
    """The records of a sniff file; InvalidInput("sniff", "...") names the bad line."""
    lines = read_text_file(path, "sniff").splitlines()
    records = []
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
            _ = record["sender"], record["receivers"], record["performative"], record["round"], record["t_s"]
        except (ValueError, KeyError, TypeError):
            raise InvalidInput("sniff", f"{path} line {number} is not a sniffer record") from None
        records.append(record)
    return records


def parse_rounds(text: str) -> tuple[int, int]:
    """"A-B" or "A" -> (A, B); InvalidInput("rounds", "...")."""
    first, _, last = text.partition("-")
    try:
        a, b = int(first), int(last or first)
    except ValueError:
        raise InvalidInput("rounds", f"expected A-B or A with round numbers >= 0, got {text!r}") from None
    if a < 0 or b < a:
        raise InvalidInput("rounds", f"expected A-B with 0 <= A <= B, got {text!r}")
    return a, b


def summary(record: dict[str, Any]) -> str:
    """A few words of a message's content."""
    c = record["content"] if isinstance(record["content"], dict) else {}
    p = record["performative"]
    if p == "inform" and "f_obj_mm" in c:
        return f"f_obj {c['f_obj_mm']:.4f} mm" + (f", failed {','.join(c['failed'])}" if c.get("failed") else "")
    if p == "cfp":
        return "target (" + ", ".join(f"{v:g}" for v in c.get("target_mm", ())) + ") mm" + \
            (", with the task's terms" if "task" in c else "")
    if p == "propose":
        return f"{c.get('move')} -> {c.get('f_obj_mm', float('nan')):.4f} mm"
    if p in ("refuse", "not-understood"):
        return str(c.get("reason", ""))
    if p == "accept-proposal":
        return str(c.get("move", ""))
    if p == "cancel":
        return f"end: {c.get('status', '')}"
    if p == "inform" and "doing" in c:
        return str(c["doing"])
    return ""


def sequence_text(records: list[dict[str, Any]], rounds: tuple[int, int] | None = None) -> str:
    """The exchange as a text sequence diagram: a column per agent (supervisor first), '|' a
    lifeline, 'o' the sender, '>' or '<' a receiver, '-' the arrow between them."""
    agents: list[str] = []
    for record in records:
        for name in (record["sender"], *record["receivers"]):
            if name not in agents:
                agents.append(name)
    if "supervisor" in agents:
        agents.remove("supervisor")
        agents.insert(0, "supervisor")
    width = max([10, *(len(a) + 2 for a in agents)])
    column = {name: i * width + width // 2 for i, name in enumerate(agents)}
    span = len(agents) * width
    lines = ["".join(name.center(width) for name in agents) + "  message"]
    start = records[0]["t_s"] if records else 0.0
    current = None
    for record in records:
        r = record["round"]
        if rounds is not None and not rounds[0] <= r <= rounds[1]:
            continue
        if r != current:
            current = r
            lines.append(f"--- round {r} ".ljust(span, "-"))
        row = [" "] * span
        for name in agents:
            row[column[name]] = "|"
        s = column[record["sender"]]
        targets = [column[n] for n in record["receivers"] if n in column]
        low, high = min([s, *targets]), max([s, *targets])
        for x in range(low, high + 1):
            row[x] = "-"
        for name in agents:
            if low < column[name] < high and column[name] not in targets:
                row[column[name]] = "+"
        for x in targets:
            row[x] = ">" if x > s else "<"
        row[s] = "o"
        label = f"{record['performative'].upper():<16} {summary(record)}"
        lines.append("".join(row) + f"  {record['t_s'] - start:9.4f} s  {label}".rstrip())
    return "\n".join(lines) + "\n"
