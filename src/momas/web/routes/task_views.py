"""What the page shows of one task besides its status: the agents panel, the sniffer (a window of
rounds of ACL messages, and the same as a file of `momas run --sniff` lines), the states of the
3-D view and the plots, and the world around the robot."""

from __future__ import annotations

import asyncio

from fastapi import APIRouter, HTTPException, Query
from fastapi.responses import Response

from momas.web.recorder import SNIFFER_ROUNDS
from momas.web.routes.state import State, find_task
from momas.web.tasks import TRAJECTORY_ROWS

SNIFFER_WINDOW_ROUNDS = 50

router = APIRouter()


@router.get("/api/tasks/{task_id}/agents", tags=["tasks"], summary="The agents panel")
async def agents(task_id: str, state: State):
    return find_task(state, task_id).recorder.agents_snapshot()


def sniffer_window(first_round: int, last_round: int | None) -> int:
    """The last round of the window from `first_round` (HTTP 422 beyond SNIFFER_WINDOW_ROUNDS rounds)."""
    last = first_round + SNIFFER_WINDOW_ROUNDS - 1 if last_round is None else last_round
    if last < first_round or last - first_round >= SNIFFER_WINDOW_ROUNDS:
        raise HTTPException(422, f"last_round: must be within first_round..first_round + {SNIFFER_WINDOW_ROUNDS - 1}")
    return last


@router.get("/api/tasks/{task_id}/messages", tags=["tasks"], summary="The sniffer: ACL messages of a window of rounds")
async def messages(task_id: str, state: State, first_round: int = Query(1, ge=0),
                   last_round: int | None = Query(None, ge=0)):
    task = find_task(state, task_id)
    last = sniffer_window(first_round, last_round)
    first_kept, last_kept = task.recorder.rounds_logged()
    return {"first_round": first_round, "last_round": last, "rounds_logged": [first_kept, last_kept],
            "messages": task.recorder.messages(first_round, last)}


@router.get("/api/tasks/{task_id}/sniff.jsonl", tags=["downloads"],
            summary="The ACL messages of a window of rounds as the lines of `momas run --sniff` (JSON lines)")
async def sniff(task_id: str, state: State, first_round: int = Query(1, ge=0),
                last_round: int | None = Query(None, ge=0)):
    task = find_task(state, task_id)
    last = sniffer_window(first_round, last_round)
    return Response(task.recorder.sniff_text(first_round, last), media_type="application/x-ndjson",
                    headers={"Content-Disposition":
                             f'attachment; filename="momas-{task.id}-sniff-rounds-{first_round}-{last}.jsonl"'})


@router.get("/api/tasks/{task_id}/sniff-run.jsonl", tags=["downloads"],
            summary="Every ACL message kept of a task (the whole run, or its last "
                    f"{SNIFFER_ROUNDS} rounds) as the lines of `momas run --sniff` (JSON lines; `momas sniff` reads them)")
async def sniff_run(task_id: str, state: State):
    task = find_task(state, task_id)
    first, last = task.recorder.rounds_logged()
    if last == 0:
        raise HTTPException(404, f"task {task.id} has no message kept (a task's messages are not stored on disk)")
    text = await asyncio.to_thread(task.recorder.sniff_text, first, last)
    return Response(text, media_type="application/x-ndjson", headers={
        "Content-Disposition": f'attachment; filename="momas-{task.id}-sniff-rounds-{first}-{last}.jsonl"'})


@router.get("/api/tasks/{task_id}/trajectory", tags=["tasks"],
            summary=f"States for the 3-D view and the plots (at most {TRAJECTORY_ROWS}, evenly thinned)")
async def trajectory(task_id: str, state: State):
    task = find_task(state, task_id)
    return await asyncio.to_thread(task.trajectory)


@router.get("/api/tasks/{task_id}/world", tags=["tasks"],
            summary="What the 3-D view draws besides the robot: obstacles, base footprint, a moving target's path")
async def world(task_id: str, state: State):
    return find_task(state, task_id).world()
