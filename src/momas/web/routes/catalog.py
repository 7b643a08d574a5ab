"""What the server offers before any task: the built-in robots, the thesis scenarios, the task
schemas and the shipped scenario files (the OpenAPI tag "app")."""

from __future__ import annotations

from fastapi import APIRouter, HTTPException, Query

from momas.limits import MAX_WEB_ROUNDS
from momas.robot.catalog import BUILTIN_ROBOTS, DEFAULT_ROBOT, load_robot
from momas.scenarios import THESIS_SCENARIOS, thesis_scenario
from momas.schema import task_json_schema
from momas.web.examples import example_files
from momas.web.scene import robot_geometry
from momas.web.schemas import WEB_TASK_SCHEMA

router = APIRouter()


@router.get("/api/health", tags=["app"])
async def health():
    return {"status": "ok"}


@router.get("/api/robot", tags=["app"], summary="A built-in robot's model for the 3-D view")
async def robot(name: str = Query(DEFAULT_ROBOT, description=f"one of {', '.join(BUILTIN_ROBOTS)}")):
    if name not in BUILTIN_ROBOTS:
        raise HTTPException(404, f"name: must be one of {', '.join(BUILTIN_ROBOTS)}")
    return robot_geometry(load_robot(name))


@router.get("/api/robots", tags=["app"], summary="The built-in robots (the names of `momas robots`)")
async def robots():
    return [{"name": name, "description": load_robot(name).description} for name in BUILTIN_ROBOTS]


@router.get("/api/scenarios", tags=["app"], summary="The five thesis scenarios")
async def scenarios():
    return [{"scenario": s.number, "target": list(s.target_mm), "base": list(s.base), "joints": list(s.joints_deg)}
            for s in map(thesis_scenario, THESIS_SCENARIOS)]


@router.get("/api/schema/task", tags=["app"],
            summary="The task schema (JSON Schema draft 2020-12): the fields of a task, as `momas schema --json`")
async def task_schema():
    return task_json_schema()


@router.get("/api/schema/task-body", tags=["app"],
            summary="What POST /api/tasks accepts (JSON Schema draft 2020-12): the task schema with a web task's "
                    f"defaults and ranges (max_rounds at most {MAX_WEB_ROUNDS}, its default; built-in robots)")
async def task_body_schema():
    return WEB_TASK_SCHEMA


@router.get("/api/examples", tags=["app"],
            summary="The scenario files shipped with momas (scenarios/examples), as task bodies for POST /api/tasks")
async def examples():
    return example_files()
