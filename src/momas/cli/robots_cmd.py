"""`momas robots`: the built-in robots with their joints and limits."""

from __future__ import annotations

import argparse
import json

from momas.cli.robot_options import add_robot_option
from momas.robot.catalog import BUILTIN_ROBOTS, SYNTHETIC_PREFIX, load_robot
from momas.robot.geometry import shape_summary
from momas.robot.model import RobotModel
from momas.robot.motion_limits import motion_limits_summary


def register(commands) -> None:
    robots = commands.add_parser("robots", help="list the built-in robots (or describe one) with joints and limits")
    add_robot_option(robots)
    robots.set_defaults(robot=None)
    robots.add_argument("--json", action="store_true", help="print JSON")
    robots.set_defaults(handler=cmd_robots)


def robot_summary(model: RobotModel) -> dict:
    """A robot as JSON: base, mount, joints with kinds and limits in surface units (deg or mm), and the
collision shapes (momas.robot.geometry: kind, chain frame, sizes in mm, placement in mm and rad)."""
    return {
        "name": model.name,
        "description": model.description,
        "base": model.base.kind,
        "mount_mm": list(model.mount_mm),
        "source": model.source.convention if model.source else None,
        "joints": [{"name": j.name, "kind": j.kind, "unit": j.surface_unit,
                    "min": j.to_surface(j.lower), "max": j.to_surface(j.upper)} for j in model.joints],
        "motion_limits": motion_limits_summary(model),
        "geometry": [shape_summary(s) for s in model.geometry],
    }


def cmd_robots(args: argparse.Namespace) -> int:
    models = [load_robot(args.robot)] if args.robot else [load_robot(name) for name in BUILTIN_ROBOTS]
    data = [robot_summary(m) for m in models]
    if args.json:
        print(json.dumps(data if args.robot is None else data[0]))
        return 0
    for robot in data:
        print(f"{robot['name']}: {robot['description']}")
        print(f"  {len(robot['joints'])} joints ({robot['source']}), base {robot['base']}, "
              f"mount ({', '.join(f'{v:g}' for v in robot['mount_mm'])}) mm")
        for j in robot["joints"]:
            print(f"    {j['name']:<16} {j['kind']:<9} [{j['min']:9.2f}, {j['max']:9.2f}] {j['unit']}")
        shapes = robot["geometry"]
        print(f"  collision geometry: {', '.join(s['name'] + ' ' + s['kind'] for s in shapes) if shapes else 'none'}")
    if args.robot is None:
        print(f"{SYNTHETIC_PREFIX}N: a spatial snake of N revolute joints (+-90 deg, reach 1200 mm) on a "
              "differential-drive base, for `momas bench --dof`")
    return 0
