"""A finished task's files: its trace (TSV), its result (the JSON of `momas run --json`), its
figures (PNG or SVG) and the motion outputs it asked for; HTTP 409 while it runs. The names: web/download_names.py."""

from __future__ import annotations

import asyncio
import json

from fastapi import APIRouter, HTTPException
from fastapi.responses import FileResponse, Response

from momas.present.run_figures import FIGURE_FORMATS, RUN_FIGURES
from momas.web.download_names import download_name
from momas.web.routes.state import State, find_task
from momas.web.task_outputs import OUTPUT_FILES
from momas.web.task_store import StoredTask
from momas.web.tasks import WebTask

FIGURE_TYPES = {"png": "image/png", "svg": "image/svg+xml"}

router = APIRouter()


def finished(task: WebTask | StoredTask) -> WebTask | StoredTask:
    """`task` if it has its result (HTTP 409 until then)."""
    if not task.has_result():
        raise HTTPException(409, f"task {task.id} is {task.state}: no result yet")
    return task


@router.get("/api/tasks/{task_id}/trace.tsv", tags=["downloads"], summary="The trace (TSV) of a finished task")
async def trace(task_id: str, state: State):
    task = find_task(state, task_id)
    return Response(finished(task).trace_tsv(), media_type="text/tab-separated-values",
                    headers={"Content-Disposition": f'attachment; filename="{download_name(task, "trace", "tsv")}"'})


@router.get("/api/tasks/{task_id}/result.json", tags=["downloads"],
            summary="The result of a finished task: the JSON of `momas run --json`")
async def result_json(task_id: str, state: State):
    task = finished(find_task(state, task_id))
    return Response(json.dumps(task.status()["result"], indent=2) + "\n", media_type="application/json",
                    headers={"Content-Disposition": f'attachment; filename="{download_name(task, "result", "json")}"'})


@router.get("/api/tasks/{task_id}/figures/{name}.{fmt}", tags=["downloads"],
            summary=f"A figure of a finished task: {', '.join(RUN_FIGURES)}, as {' or '.join(FIGURE_FORMATS)}")
async def figure(task_id: str, name: str, fmt: str, state: State):
    task = find_task(state, task_id)
    if name not in RUN_FIGURES:
        raise HTTPException(404, f"name: must be one of {', '.join(RUN_FIGURES)}")
    if fmt not in FIGURE_FORMATS:
        raise HTTPException(404, f"format: must be one of {', '.join(FIGURE_FORMATS)}")
    data = await asyncio.to_thread(finished(task).figure_file, name, fmt)
    return Response(data, media_type=FIGURE_TYPES[fmt],
                    headers={"Content-Disposition": f'attachment; filename="{download_name(task, name, fmt)}"'})


@router.get("/api/tasks/{task_id}/outputs/{name}", tags=["downloads"],
            summary="A motion output of a finished task: timed-trajectory.json or rosbag.zip (asked for in its body)",
            responses={404: {"description": "no such output, or the task did not ask for it"}})
async def task_output(task_id: str, name: str, state: State):
    """The timed trajectory or the ROS 2 bag (zipped) a task asked for (web/task_outputs.py)."""
    task = finished(find_task(state, task_id))
    if name not in OUTPUT_FILES:
        raise HTTPException(404, f"name: must be one of {', '.join(OUTPUT_FILES)}")
    key, suffix, media_type = OUTPUT_FILES[name]
    path = state.tasks.store.folder / f"{task.id}{suffix}"
    if not path.is_file():
        raise HTTPException(404, f"task {task.id} made no {key} (ask for it in the task's body: {key}: true)")
    stem, _, extension = name.partition(".")
    return FileResponse(path, media_type=media_type, filename=download_name(task, stem, extension))
