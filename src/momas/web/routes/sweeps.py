"""The footstep sweep: its options, start one (`momas sweep`, then `momas report`, in a folder of
the app's data folder: web/sweeps.py), cancel, list, and its report page and figures."""

from __future__ import annotations

import asyncio

from fastapi import APIRouter, Body, HTTPException
from fastapi.responses import FileResponse

from momas.web.routes.downloads import FIGURE_TYPES
from momas.web.routes.state import AppState, State
from momas.web.schemas import SweepBody, SweepCreated, SweepStatus
from momas.web.security import REPORT_CSP
from momas.web.sweeps import ACTIVE, SweepRun, check_sweep_options, sweep_choices_json

router = APIRouter()


def find_sweep(state: AppState, sweep_id: str) -> SweepRun:
    """The sweep `sweep_id` (HTTP 404 if there is none)."""
    try:
        return state.sweeps.get(sweep_id)
    except KeyError:
        raise HTTPException(404, f"no sweep {sweep_id!r}") from None


@router.get("/api/sweeps/options", tags=["sweeps"], summary="The options of a sweep (those of `momas sweep`)")
async def sweep_options():
    return sweep_choices_json()


@router.post("/api/sweeps", status_code=201, response_model=SweepCreated, tags=["sweeps"],
             responses={429: {"description": "a sweep is already running"}})
async def create_sweep(state: State, body: SweepBody = Body(SweepBody())):  # optional: SweepBody's defaults, one schema
    """Run `momas sweep` with these options, then `momas report`, in a folder of the app's data folder."""
    options = body.model_dump(exclude_none=True)
    await asyncio.to_thread(check_sweep_options, options)  # InvalidInput: 422 naming the field
    try:
        return {"id": state.sweeps.create(options).id}
    except RuntimeError as exc:
        raise HTTPException(429, str(exc)) from None


@router.post("/api/sweeps/{sweep_id}/cancel", response_model=SweepStatus, tags=["sweeps"],
             responses={409: {"description": "the sweep has ended"}})
async def cancel_sweep(sweep_id: str, state: State):
    """Stop a running sweep or its report (the runs done stay in its folder)."""
    sweep = find_sweep(state, sweep_id)
    if sweep.state not in ACTIVE:
        raise HTTPException(409, f"sweep {sweep_id} is {sweep.state}: nothing to cancel")
    await asyncio.to_thread(sweep.cancel)
    return sweep.status()


@router.get("/api/sweeps", tags=["sweeps"], response_model=list[SweepStatus])
async def list_sweeps(state: State):
    """Every sweep of the data folder, oldest first (those of earlier servers too)."""
    return [s.status() for s in state.sweeps.all()]


@router.get("/api/sweeps/{sweep_id}", response_model=SweepStatus, tags=["sweeps"])
async def get_sweep(sweep_id: str, state: State):
    return find_sweep(state, sweep_id).status()


@router.get("/api/sweeps/{sweep_id}/report.html", tags=["sweeps"])
async def sweep_report(sweep_id: str, state: State):
    path = find_sweep(state, sweep_id).report_path()
    if path is None:
        raise HTTPException(404, "the report is not written yet")
    return FileResponse(path, media_type="text/html", headers={"Content-Security-Policy": REPORT_CSP})


@router.get("/api/sweeps/{sweep_id}/figures/{name}", tags=["sweeps"])
async def sweep_figure(sweep_id: str, name: str, state: State):
    path = find_sweep(state, sweep_id).figure_path(name)
    if path is None:
        raise HTTPException(404, f"no figure {name!r} in this sweep")
    return FileResponse(path, media_type=FIGURE_TYPES[path.suffix[1:]])
