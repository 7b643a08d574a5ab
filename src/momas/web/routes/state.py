"""What the routes share: the app's task and sweep managers and its live connections.

`create_app` builds one AppState and keeps it on the app (`app.state.momas`); a route asks for it
as a FastAPI dependency (`state: State`), so no route reads a global. Adding it to a route adds
nothing to the OpenAPI document (it has no parameter of the request)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from fastapi import Depends, HTTPException
from starlette.requests import HTTPConnection

from momas.web.live import LiveHub
from momas.web.sweeps import SweepManager
from momas.web.task_store import StoredTask
from momas.web.tasks import TaskGone, TaskManager, WebTask


@dataclass(frozen=True)
class AppState:
    """The app's running parts: `tasks` (web/tasks.py), `sweeps` (web/sweeps.py), `live` (the
    page's live connections, web/live.py: a control pokes them)."""

    tasks: TaskManager
    sweeps: SweepManager
    live: LiveHub


def app_state(connection: HTTPConnection) -> AppState:
    """The AppState of the app serving this request or WebSocket."""
    return connection.app.state.momas


State = Annotated[AppState, Depends(app_state)]


def find_task(state: AppState, task_id: str) -> WebTask | StoredTask:
    """The task `task_id`: HTTP 404 if there is none, 410 if the retention deleted it."""
    try:
        return state.tasks.get(task_id)
    except TaskGone as exc:
        raise HTTPException(410, exc.args[0]) from None
    except KeyError:
        raise HTTPException(404, f"no task {task_id!r}") from None
