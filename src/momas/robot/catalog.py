"""Finding robots: the built-ins, synthetic chains, and user files (YAML or URDF).

`load_robot(NAME|PATH)`: a built-in name (`robuter_ulm`, `planar3`, `kuka_iiwa14`), `synthetic:N`
(a spatial snake of N revolute joints on a differential-drive base, for scaling studies), a robot
YAML file (DH/MDH rows, or a `urdf:` reference), or a bare `.urdf` file (a fixed-base arm).
"""

from __future__ import annotations

import importlib.util
import math
import re
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from momas.errors import RobotFileError
from momas.input_files import load_yaml, read_text_file
from momas.limits import MAX_JOINTS
from momas.robot.model import BaseSpec, DHRow, JointSpec, RobotModel, RobotSource, compile_chain, dh_steps, parse_robot
from momas.robot.motion_limits import JointMotionLimits, MotionLimits, parse_motion_limits
from momas.robot.urdf import load_urdf_chain, urdf_file_error

DEFAULT_ROBOT = "robuter_ulm"
BUILTIN_ROBOTS = ("robuter_ulm", "planar3", "kuka_iiwa14")
SYNTHETIC_PREFIX = "synthetic:"
SYNTHETIC_MAX_JOINTS = MAX_JOINTS
SYNTHETIC_REACH_MM = 1200.0
SYNTHETIC_MOUNT_MM = (0.0, 0.0, 500.0)
SYNTHETIC_LIMIT_DEG = 90.0
# The synthetic robots' motion limits (estimates, as robuter_ulm's): rad/s, rad/s^2, rad/s^3; mm/s...
SYNTHETIC_JOINT_LIMITS = JointMotionLimits(math.radians(45.0), math.radians(90.0), math.radians(450.0))
SYNTHETIC_BASE_LINEAR = (300.0, 300.0, 1500.0)
SYNTHETIC_BASE_ANGULAR = (math.radians(45.0), math.radians(90.0), math.radians(450.0))


def load_robot(name_or_path: str | Path = DEFAULT_ROBOT) -> RobotModel:
    """Load a built-in robot by name, `synthetic:N`, or a robot file (YAML or URDF) by path."""
    text = str(name_or_path)
    if text in BUILTIN_ROBOTS or text.startswith(SYNTHETIC_PREFIX):
        return _named_robot(text)
    path = Path(name_or_path)
    if not path.is_file():
        raise RobotFileError(
            "robot", f"no built-in robot or file named {text!r} "
            f"(built-ins: {', '.join(BUILTIN_ROBOTS)}, synthetic:N; or a .yaml / .urdf file)")
    if path.suffix.lower() == ".urdf":
        fail = urdf_file_error(path)
        frames, joints, source, geometry = load_urdf_chain(path, None, fail)
        return RobotModel(path.stem, f"fixed-base arm from {path.name}", frames, joints, (0.0, 0.0, 0.0),
                          BaseSpec("fixed"), source, parse_motion_limits(None, joints, False, fail, source.urdf_limits),
                          geometry)
    return _parse_yaml(read_text_file(path, "robot", RobotFileError), str(path), folder=path.resolve().parent)


@lru_cache(maxsize=64)
def _named_robot(text: str) -> RobotModel:
    if text in BUILTIN_ROBOTS:
        data_text = resources.files("momas.robots").joinpath(f"{text}.yaml").read_text()
        return _parse_yaml(data_text, f"built-in robot {text}", folder=None)
    count = text[len(SYNTHETIC_PREFIX):]
    if not (count.isascii() and count.isdigit()) or not 1 <= int(count) <= SYNTHETIC_MAX_JOINTS:
        raise RobotFileError("robot", f"synthetic:N needs an integer N in 1..{SYNTHETIC_MAX_JOINTS}, got {text!r}")
    return synthetic_robot(int(count))


def _parse_yaml(text: str, source: str, folder: Path | None) -> RobotModel:
    data = load_yaml(text, source, RobotFileError)

    def urdf_loader(spec: dict, fail):
        tip = spec.get("tip")
        if "package" in spec:
            urdf_path = package_file(spec["package"], spec.get("path"), fail)
        elif isinstance(spec.get("file"), str):
            urdf_path = Path(spec["file"])
            if not urdf_path.is_absolute():
                urdf_path = (folder or Path.cwd()) / urdf_path
        else:
            raise fail("urdf", "needs file: PATH or package: NAME with path: PATH")
        return load_urdf_chain(urdf_path, tip, fail)

    return parse_robot(data, source, urdf_loader)


_PACKAGE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")


def package_file(package: Any, inner: Any, fail) -> Path:
    """The file at `inner` (a relative path) inside the installed Python package `package`
    (`urdf: {package: NAME, path: PATH}`), found without importing anything: importlib locates the
    top-level package, its subpackages are its folders. The path may not leave the package's folder.
    `fail(key, why)` makes the errors (urdf.package, urdf.path)."""
    if not isinstance(package, str) or not _PACKAGE_NAME.fullmatch(package):
        raise fail("urdf.package", f"must be a Python package name (dotted identifiers), got {package!r}")
    if not isinstance(inner, str) or not inner:
        raise fail("urdf.path", "the file's path inside the package is missing")
    top, *subpackages = package.split(".")
    spec = importlib.util.find_spec(top)  # a top-level name: located, not imported
    if spec is None:
        install = "'momas[sim]'" if package == "rtbdata" else package
        raise fail("urdf.package", f"the Python package {package!r} is not installed (pip install {install})")
    if not spec.submodule_search_locations:
        raise fail("urdf.package", f"{top!r} is a module, not a package (a folder of files)")
    for location in spec.submodule_search_locations:
        folder = Path(location, *subpackages).resolve()
        if not folder.is_dir():
            continue
        path = (folder / inner).resolve()
        if Path(inner).is_absolute() or not path.is_relative_to(folder):
            raise fail("urdf.path", f"must be a relative path inside the package {package!r}, got {inner!r}")
        return path
    raise fail("urdf.package", f"the package {top!r} has no subpackage {package!r}")


def synthetic_robot(n_joints: int) -> RobotModel:
    """A spatial snake of `n_joints` revolute joints on a differential-drive base.

    MDH rows: the first joint is vertical (yaw); the next ones alternate twists of +90 and -90 deg
    (pitch, yaw, pitch...), every link SYNTHETIC_REACH_MM / n long, limits +-90 deg; mounted at
    z = 500 mm. Straight along x at zero.
    """
    link_mm = SYNTHETIC_REACH_MM / n_joints
    limit = math.radians(SYNTHETIC_LIMIT_DEG)
    rows = [DHRow("joint1", 0.0, 0.0, 0.0, 0.0, 0)]
    for k in range(1, n_joints):
        twist = math.pi / 2 if k % 2 else -math.pi / 2
        rows.append(DHRow(f"joint{k + 1}", twist, link_mm, 0.0, 0.0, k))
    rows.append(DHRow("tool", 0.0, link_mm, 0.0, 0.0, None))
    joints = tuple(JointSpec(f"joint{k + 1}", -limit, limit) for k in range(n_joints))
    return RobotModel(
        name=f"{SYNTHETIC_PREFIX}{n_joints}",
        description=f"synthetic spatial snake, {n_joints} revolute joints, reach {SYNTHETIC_REACH_MM:g} mm, "
                    "on a differential-drive base",
        frames=compile_chain(dh_steps(tuple(rows), "mdh")),
        joints=joints,
        mount_mm=SYNTHETIC_MOUNT_MM,
        base=BaseSpec("differential_drive", (600.0, 400.0), 80.0, 350.0),
        source=RobotSource("mdh", tuple(rows)),
        motion_limits=MotionLimits((SYNTHETIC_JOINT_LIMITS,) * n_joints, SYNTHETIC_BASE_LINEAR, SYNTHETIC_BASE_ANGULAR,
                                   "estimates (a synthetic robot)"),
    )
