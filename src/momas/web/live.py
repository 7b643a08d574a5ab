"""The page's one live connection: a WebSocket at /api/live carries the updates of every task.

A browser opens at most 6 HTTP/1.1 connections to a server; one event stream per running task
used them all up, and then nothing else (Stop, Start) got through. This one connection carries
every task's list entry and console, and the live views of the one task the page shows; clicks go
as ordinary requests on the connections left free.

The browser sends `{"watch": ID, "next": N}` (or `{"watch": null}`) when it shows another task:
N is how many of that task's states it has already (`rows.next` of the last frame). The server
sends a frame (JSON) at most every UPDATE_PERIOD_S, and at once after a browser message or a
control (`LiveHub.poke`), only when something changed:

- `tasks`: the list entries (task_store.task_summary) that are new or changed since the last frame;
- `requests`: {id: the task's request (POST /api/tasks body)} for the tasks new to this connection;
- `removed`: the ids no longer on the server (deleted, or pruned by --keep-tasks);
- `console`: {id: [new console lines]};
- `watched`: the shown task's live views: `id`, `state`, `round`, `target_mm`, `agents`,
  `rounds_logged`, and while it runs `rows` (its states from N, at most LIVE_ROWS_PER_UPDATE,
  thinned; `rows.next` is the next N). Sent every frame while the task runs, once more when it has
  ended, and once when the browser starts watching an ended task (whose states are fetched from
  GET /api/tasks/ID/trajectory when it is opened).
"""

from __future__ import annotations

import asyncio
import json
import threading
from typing import Any

from starlette.websockets import WebSocket, WebSocketDisconnect

from momas.limits import json_depth_exceeds
from momas.web.tasks import TaskManager, rows_payload

UPDATE_PERIOD_S = 0.1      # at most 10 frames a second per connection
LIVE_ROWS_PER_UPDATE = 300  # states per frame (thinned beyond); the whole path comes with the trajectory
MAX_CLIENT_MESSAGE_BYTES = 1024  # a watch message is ~40 bytes


class LiveHub:
    """The open live connections of the app; `poke` wakes them all (a control changed a task)."""

    def __init__(self):
        self._wakes: set[asyncio.Event] = set()

    def poke(self) -> None:
        for wake in self._wakes:
            wake.set()

    async def serve(self, websocket: WebSocket, tasks: TaskManager) -> None:
        await websocket.accept()
        connection = LiveConnection(tasks)
        wake = asyncio.Event()
        self._wakes.add(wake)
        listener = asyncio.create_task(_listen(websocket, connection, wake))
        first = True  # the first frame is always sent (the page is ready once it has the task list)
        try:
            while not listener.done():
                frame = await asyncio.to_thread(connection.frame)
                if frame is not None or first:
                    first = False
                    await websocket.send_text(json.dumps(frame or {}, separators=(",", ":")))
                wake.clear()
                try:
                    await asyncio.wait_for(wake.wait(), UPDATE_PERIOD_S)
                except TimeoutError:
                    pass
        except (WebSocketDisconnect, RuntimeError):  # closed by the browser while sending
            pass
        finally:
            self._wakes.discard(wake)
            listener.cancel()


async def _listen(websocket: WebSocket, connection: LiveConnection, wake: asyncio.Event) -> None:
    """Read the browser's watch messages until it goes away."""
    try:
        while True:
            text = await websocket.receive_text()
            if len(text) <= MAX_CLIENT_MESSAGE_BYTES:
                connection.take(text)
                wake.set()
    except (WebSocketDisconnect, RuntimeError, KeyError):
        pass


class LiveConnection:
    """What one browser has been sent; `frame` is what it lacks (None if nothing)."""

    def __init__(self, tasks: TaskManager):
        self._tasks = tasks
        self._summaries: dict[str, dict[str, Any]] = {}
        self._console: dict[str, int] = {}
        self._watch: str | None = None
        self._next = 0
        self._watched_final = False  # the watched task's views have been sent since it ended
        self._lock = threading.Lock()  # `take` runs on the event loop, `frame` in a worker thread

    def take(self, text: str) -> None:
        """A browser message: {"watch": ID or null, "next": N >= 0}; anything else is ignored."""
        if json_depth_exceeds(text.encode()):  # the parser would recurse out of its stack
            return
        try:
            message = json.loads(text)
            watch, next_row = message.get("watch"), message.get("next", 0)
        except (ValueError, AttributeError, RecursionError):
            return
        if (watch is None or isinstance(watch, str)) and isinstance(next_row, int) and next_row >= 0:
            with self._lock:
                self._watch, self._next, self._watched_final = watch, next_row, False

    def frame(self) -> dict[str, Any] | None:
        frame: dict[str, Any] = {}
        present = self._tasks.all()
        ids = {task.id for task in present}
        removed = [tid for tid in self._summaries if tid not in ids]
        for tid in removed:
            del self._summaries[tid]
            self._console.pop(tid, None)
        changed, requests, console = [], {}, {}
        for task in present:
            summary = task.list_entry()
            if task.id not in self._summaries:
                requests[task.id] = task.request_json()
            if self._summaries.get(task.id) != summary:
                self._summaries[task.id] = summary
                changed.append(summary)
            lines = task.recorder.console_since(self._console.get(task.id, 0))
            if lines:
                self._console[task.id] = self._console.get(task.id, 0) + len(lines)
                console[task.id] = lines
        for key, value in (("tasks", changed), ("requests", requests), ("removed", removed), ("console", console)):
            if value:
                frame[key] = value
        watched = self._watched()
        if watched is not None:
            frame["watched"] = watched
        return frame or None

    def _watched(self) -> dict[str, Any] | None:
        with self._lock:
            watch, next_row, final = self._watch, self._next, self._watched_final
        try:
            task = self._tasks.get(watch) if watch is not None else None
        except KeyError:
            return None
        if task is None or final:
            return None
        ended = task.finished.is_set()
        # Agents first, then states: the states sent are never older than the agents panel's view.
        round_no, agents = task.recorder.round, task.recorder.agents_snapshot()
        views = {"id": task.id, "state": task.state, "round": round_no, "target_mm": task.target_mm,
                 "agents": agents, "rounds_logged": task.recorder.rounds_logged()}
        rows = None if ended else rows_payload(task, next_row, LIVE_ROWS_PER_UPDATE)
        with self._lock:
            if (self._watch, self._next) != (watch, next_row):  # the browser chose another task meanwhile
                return None
            if ended:
                self._watched_final = True
            else:
                self._next = rows["next"]
                views["rows"] = rows
        return views
