"""A finished task's files: its trace (TSV), its result (the JSON of `momas run --json`) and its
figures (PNG or SVG); HTTP 409 while it runs. The names: web/download_names.py."""

from __future__ import annotations

import asyncio
import json

from fastapi import APIRouter, HTTPException
from fastapi.responses import Response

from momas.present.run_figures import FIGURE_FORMATS, RUN_FIGURES
from momas.web.download_names import download_name
from momas.web.routes.state import State, find_task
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
