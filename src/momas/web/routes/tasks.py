"""A task's life: start one, list them, delete an ended one, the simulator controls (pause,
resume, step, pace), stop, operator faults, and the page's live connection (/api/live, which
carries every task's updates; web/live.py)."""

from __future__ import annotations

import asyncio

from fastapi import APIRouter, Body, HTTPException, Request, WebSocket

from momas.web.routes.state import AppState, State, find_task
from momas.web.schemas import (TASK_BODY_SCHEMA, FaultBody, PaceBody, TaskControls, TaskCreated, TaskStatus,
                               TaskSummary, parse_task_body)
from momas.web.tasks import TaskFinished, TaskGone, TaskNotPaused, TaskRunning, TooManyTasks

router = APIRouter()


@router.post("/api/tasks", status_code=201, response_model=TaskCreated, tags=["tasks"],
             responses={413: {"description": "body too large (momas.limits)"},
                        422: {"description": "invalid body (the message names the field)"},
                        429: {"description": "too many tasks running"}},
             openapi_extra={"requestBody": {"required": True,
                                            "content": {"application/json": {"schema": TASK_BODY_SCHEMA}}}})
async def create_task(request: Request, state: State):
    """Start a task (the names of `momas run`, a TaskBody); it runs in the background. The body is
    validated and the task resolved in a worker thread: the event loop keeps answering."""
    raw = await request.body()
    try:
        task = await asyncio.to_thread(
            lambda: state.tasks.create(parse_task_body(raw, request.headers.get("content-type", ""))))
    except TooManyTasks as exc:
        raise HTTPException(429, str(exc)) from None
    return {"id": task.id, "number": task.number}


@router.get("/api/tasks", response_model=list[TaskSummary], tags=["tasks"],
            summary="All tasks on the server, whoever started them, oldest first: running, ended, stored on disk")
async def list_tasks(state: State):
    """Each task's list entry and request, without its result or states (GET /api/tasks/ID,
    /trajectory): the page's live connection (/api/live) sends the same entries."""
    return [{**t.list_entry(), "request": t.request_json()} for t in state.tasks.all()]


@router.delete("/api/tasks/{task_id}", tags=["tasks"], responses={409: {"description": "the task is running"},
                                                                  410: {"description": "already deleted"}})
async def delete_task(task_id: str, state: State):
    """Delete an ended task and its files (record, trace, trajectory); it answers 410 from then on."""
    try:
        state.tasks.delete(task_id)
    except TaskGone as exc:
        raise HTTPException(410, exc.args[0]) from None
    except KeyError:
        raise HTTPException(404, f"no task {task_id!r}") from None
    except TaskRunning as exc:
        raise HTTPException(409, str(exc)) from None
    state.live.poke()
    return {"id": task_id, "deleted": True}


def control(state: AppState, task_id: str, action: str, *args):
    """Apply a simulator control (pause, resume, step, set_pace) to a running task (either runtime)."""
    task = find_task(state, task_id)
    try:
        getattr(task, action)(*args)
    except (TaskFinished, TaskNotPaused) as exc:
        raise HTTPException(409, str(exc)) from None
    state.live.poke()
    return {"id": task.id, "round": task.recorder.round, **task.controls()}


CONTROLS = {"response_model": TaskControls, "tags": ["controls"],
            "responses": {409: {"description": "the task has ended (or, for step, is not paused)"}}}


@router.post("/api/tasks/{task_id}/pause", **CONTROLS)
async def pause_task(task_id: str, state: State):
    """Hold the task at the next round it opens (its agents are not asked until resume or step)."""
    return control(state, task_id, "pause")


@router.post("/api/tasks/{task_id}/resume", **CONTROLS)
async def resume_task(task_id: str, state: State):
    """Go on at the task's pace."""
    return control(state, task_id, "resume")


@router.post("/api/tasks/{task_id}/step", **CONTROLS)
async def step_task(task_id: str, state: State):
    """Let a paused task run exactly one more round, then hold it again (409 if not paused)."""
    return control(state, task_id, "step")


@router.post("/api/tasks/{task_id}/pace", **CONTROLS)
async def pace_task(task_id: str, state: State, body: PaceBody = Body(...)):
    """Change the pace from the next round on: `{"rounds_per_s": 50}`, or null for full speed."""
    return control(state, task_id, "set_pace", body.rounds_per_s)


@router.websocket("/api/live")
async def live_updates(websocket: WebSocket, state: State):
    """The page's one live connection (web/live.py): every task's list entry and console, the
    shown task's views."""
    await state.live.serve(websocket, state.tasks)


@router.get("/api/tasks/{task_id}", response_model=TaskStatus, tags=["tasks"])
async def get_task(task_id: str, state: State):
    """The task's state, and the JSON of `momas run --json` when done."""
    return find_task(state, task_id).status()


@router.post("/api/tasks/{task_id}/stop", tags=["tasks"], responses={409: {"description": "the task has ended"}})
async def stop_task(task_id: str, state: State):
    """End the task when the next round opens (status "stopped")."""
    task = find_task(state, task_id)
    try:
        task.stop()
    except TaskFinished as exc:
        raise HTTPException(409, str(exc)) from None
    state.live.poke()
    return {"id": task.id, "stopping": True}


@router.post("/api/tasks/{task_id}/faults", tags=["tasks"], responses={409: {"description": "the task has ended"}})
async def break_part(task_id: str, body: FaultBody, state: State):
    """Break a joint or the base in the middle of the run (from the next round on)."""
    task = find_task(state, task_id)
    try:
        task.break_part(body.part, body.silent)
    except TaskFinished as exc:
        raise HTTPException(409, str(exc)) from None
    return {"id": task.id, "part": body.part}
