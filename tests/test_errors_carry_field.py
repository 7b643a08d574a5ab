"""Errors carry their field (issue 23, point 3): every InvalidInput names the input at fault in
`exc.field` (a path for a nested value, the key for a file's), with the text users have always seen
(the lines below are those of the commit before the change, byte for byte), and no code reads a
field back out of an error's text."""

import ast
import pickle
from pathlib import Path

import pytest

from conftest import momas_in_process
from factories import make_agents
from momas.api import resolve
from momas.cli.task_options import checked_file_request
from momas.errors import InvalidInput, RobotFileError, field_parts
from momas.robot.catalog import load_robot
from momas.schema import FIELDS, TaskRequest
from web_helpers import web_app, web_client

SRC = Path(__file__).resolve().parents[1] / "src" / "momas"
LIMITS = "within +-100000 mm and radius_mm in (0, 100000] mm"
BASE_TYPE = "must be one of differential_drive, fixed, got 'hovercraft'"

FILES = {
    "obstacles.yaml": "target_mm: [600, 0, 900]\nrobot: planar3\nobstacles:\n"
                      "  - circle: {centre_mm: [2000, 0], radius_mm: 100}\n"
                      "  - circle: {centre_mm: [0, 0], radius_mm: -5}\n",
    "solid.yaml": "target_mm: [600, 0, 900]\nobstacles:\n  - box: {centre_mm: [0, 0, 0], size_mm: [1, 2], yaw_deg: 0}\n",
    "fault.yaml": "scenario: 1\nfaults: {round: 3}\n",
    "unknown.yaml": "scenario: 1\nfaults: {joint: [2]}\n",
    "trajectory.yaml": "target_mm: [600, 0, 900]\ntrajectory: {type: circle, radius: -1}\n",
    "list.yaml": "- 1\n- 2\n",
    "broken.yaml": "scenario: [1\n",
    "robot.yaml": "name: bad\nbase: {type: hovercraft}\nmount_mm: [0, 0, 0]\nchain: []\n",
}


@pytest.fixture()
def files(tmp_path):
    for name, text in FILES.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "with_robot.yaml").write_text(f"target_mm: [600, 0, 900]\nrobot: {tmp_path / 'robot.yaml'}\n")
    return tmp_path


def raised(make) -> InvalidInput:
    with pytest.raises(InvalidInput) as info:
        make()
    return info.value


@pytest.mark.parametrize("make, field, text", [
    (lambda: TaskRequest(scenario=9), "scenario", "scenario: must be an integer in 1..5, got 9"),
    (lambda: TaskRequest(target_mm=(1, 2)), "target_mm",
     "target_mm: must be 3 finite numbers >= -100000 and <= 100000 (mm), got 2"),
    (lambda: TaskRequest(scenario=1, step_policy="wild"), "step_policy",
     "step_policy: must be one of fixed, halving, fuzzy, adaptive, success-rule, exact, composed, got 'wild'"),
    (lambda: resolve(TaskRequest(scenario=1, fault_round=3)), "fault_round",
     "fault_round: name the broken parts with broken_joints and/or broken_base"),
    (lambda: resolve(TaskRequest(target_mm=(600, 0, 900),
                                 obstacles=({"circle": {"centre_mm": [0, 0], "radius_mm": -1}},))),
     "obstacles[0].circle", f"obstacles[0].circle: needs centre_mm [x, y] {LIMITS}"),
    (lambda: load_robot("nosuchrobot"), "robot",
     "robot: no built-in robot or file named 'nosuchrobot' (built-ins: robuter_ulm, planar3, kuka_iiwa14, "
     "synthetic:N; or a .yaml / .urdf file)"),
])
def test_a_task_error_carries_its_field_and_todays_text(make, field, text):
    exc = raised(make)
    assert exc.field == field and str(exc) == text and exc.within == ()
    assert str(exc) == f"{exc.field}: {exc.message}"


def test_a_range_or_choice_error_carries_the_allowed_values():
    from momas.control.obstacle_kinds import parse_obstacles
    from momas.runtime import runner

    runtime = raised(lambda: runner("threads"))
    assert (runtime.field, runtime.allowed, str(runtime)) == \
        ("runtime", "one of direct, spade", "runtime: must be one of direct, spade, got 'threads'")
    key = raised(lambda: parse_obstacles([{"circle": {"centre_mm": [0, 0], "radius_mm": 1, "colour": "red"}}]))
    assert (key.field, key.allowed) == ("obstacles[0].circle.colour", "centre_mm, radius_mm")
    assert str(key) == "obstacles[0].circle.colour: unknown key (allowed: centre_mm, radius_mm)"


def test_a_schema_error_carries_the_allowed_values():
    assert raised(lambda: TaskRequest(scenario=9)).allowed == "an integer in 1..5"
    unknown = raised(lambda: TaskRequest(scenario=1, bogus=1))
    assert unknown.field == "bogus" and unknown.allowed == ", ".join(FIELDS)
    assert str(unknown) == f"bogus: unknown field (allowed: {', '.join(FIELDS)})"


@pytest.mark.parametrize("name, field, rest", [
    ("obstacles.yaml", "obstacles[1].circle", f"needs centre_mm [x, y] {LIMITS}"),
    ("solid.yaml", "obstacles[0].box.size_mm", "must be three numbers in 0.001..100000 mm [lx, ly, lz]"),
    ("fault.yaml", "faults.round", "name the broken parts with broken_joints and/or broken_base"),  # fault_round
    ("unknown.yaml", "faults.joint", "unknown key (allowed: joints, base, round, silent)"),
    ("trajectory.yaml", "trajectory", "radius: must be a number in (0, 100000] (mm), got -1"),  # trajectory_params
    ("list.yaml", "<top>", "must be a mapping of keys to values"),
    ("broken.yaml", None, "not valid YAML: line 2: expected ',' or ']', but got '<stream end>'"),
])
def test_a_scenario_file_error_names_the_file_and_the_files_key(files, name, field, rest):
    exc = raised(lambda: checked_file_request(str(files / name)))
    assert exc.field == field and exc.within == ("scenario_file", str(files / name))
    assert str(exc) == f"scenario_file: {files / name}: {field + ': ' if field else ''}{rest}"
    line = f"momas run: error: --scenario-file: {files / name}: {field + ': ' if field else ''}{rest}\n"
    assert momas_in_process("run", "--scenario-file", str(files / name)).stderr == line


def test_a_robot_file_error_names_the_key_in_the_file(files):
    path = str(files / "robot.yaml")
    exc = raised(lambda: load_robot(path))
    assert isinstance(exc, RobotFileError) and exc.field == "base.type" and exc.within == (path,)
    assert str(exc) == f"{path}: base.type: {BASE_TYPE}"
    assert momas_in_process("run", "--scenario", "1", "--robot", path).stderr == \
        f"momas run: error: {path}: base.type: {BASE_TYPE}\n"  # a file, not an option: as it is
    nested = raised(lambda: checked_file_request(str(files / "with_robot.yaml")))
    assert nested.field == "base.type" and nested.within == ("scenario_file", str(files / "with_robot.yaml"), path)


@pytest.mark.parametrize("args, line", [
    (("run", "--scenario", "9"), "--scenario: must be an integer in 1..5, got 9"),
    (("run", "--scenario", "1", "--fault-round", "3"), "--fault-round: name the broken parts with broken_joints and/or broken_base"),
    (("run", "--target", "1,2,1e9"),
     "--target: must be 3 finite numbers >= -100000 and <= 100000 (mm), got 1000000000.0 (value 3)"),
    (("run", "--scenario", "1", "--trajectory", "circle", "--trajectory-params", "radius=-1"),
     "--trajectory-params: radius: must be a number in (0, 100000] (mm), got -1.0"),
    (("serve", "--max-tasks", "0"), "--max-tasks: must be an integer >= 1, got 0"),
    # a field with a digit was never renamed (the old pattern took letters and "_" only): kept so
    (("bench", "--concurrent-tasks", "1", "--p99-limit-ms", "0"), "p99_limit_ms: must be a number in (0, 60000] ms, got 0"),
])
def test_the_cli_names_the_field_by_its_option(args, line):
    proc = momas_in_process(*args)
    assert proc.returncode == 2 and proc.stderr == f"momas {args[0]}: error: {line}\n"


def test_an_operator_fault_names_the_part():
    supervisor, _ = make_agents(scenario=1)
    exc = raised(lambda: supervisor.inject_fault("joint9"))
    assert exc.field == "part" and str(exc).startswith("part: must be one of ") and str(exc).endswith(", got 'joint9'")


def test_under_and_in_file_re_root_the_field_and_pickling_keeps_them():
    exc = InvalidInput("circle", "needs a radius", "(0, 100000] mm")
    assert exc.under("obstacles[0]").field == "obstacles[0].circle"
    assert InvalidInput("[2]", "why").under("points_mm").field == "points_mm[2]"
    assert InvalidInput(None, "why").under("obstacles").field == "obstacles"
    placed = exc.under("obstacles[0]").in_file("s.yaml", "scenario_file")
    assert str(placed) == "scenario_file: s.yaml: obstacles[0].circle: needs a radius"
    again = pickle.loads(pickle.dumps(placed))  # as a sweep's worker process sends it back
    assert (type(again), again.field, again.within, again.allowed, str(again)) == \
        (InvalidInput, placed.field, placed.within, "(0, 100000] mm", str(placed))


@pytest.mark.parametrize("field, parts", [
    ("target_mm", ("target_mm",)), ("obstacles[0].circle", ("obstacles", "0", "circle")),
    ("obstacles[12].box.size_mm", ("obstacles", "12", "box", "size_mm")),
    ("--host", None), ("p99_limit_ms", None), ("joint elbow.axis", None), ("<top>", None), (None, None),
])
def test_field_parts_are_the_web_locs(field, parts):
    assert field_parts(field) == parts


def test_the_web_422_locates_a_nested_field(tmp_path):
    with web_client(web_app(tmp_path / "data")) as client:
        body = {"target_mm": [600, 0, 900], "obstacles": [{"circle": {"centre_mm": [0, 0], "radius_mm": -1}}]}
        response = client.post("/api/tasks", json=body)
    assert response.status_code == 422
    assert response.json() == {"detail": [{"loc": ["body", "obstacles", "0", "circle"], "type": "value_error",
                                           "msg": f"obstacles[0].circle: needs centre_mm [x, y] {LIMITS}"}]}


REGEX_CALLS = {"match", "search", "fullmatch", "sub", "subn", "findall", "finditer", "split"}


def _error_names(tree: ast.AST) -> set[str]:
    """The names an error is bound to in a module: `except ... as NAME`, and parameters annotated
    with an error class (exc: InvalidInput) or named message."""
    names = {"message"}
    for node in ast.walk(tree):
        if isinstance(node, ast.ExceptHandler) and node.name:
            names.add(node.name)
        elif isinstance(node, ast.arg) and node.annotation is not None:
            if any(word in ast.unparse(node.annotation) for word in ("Error", "InvalidInput", "Exception")):
                names.add(node.arg)
    return names


def regex_reads_of_errors(source: str) -> list[str]:
    """The calls in `source` of a regex (re.X or a compiled pattern's method) on an error or its text."""
    tree = ast.parse(source)
    errors = _error_names(tree)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr in REGEX_CALLS:
            owner = ast.unparse(node.func.value)
            if owner != "re" and not owner.isupper():
                continue  # not a regex (a module's patterns are UPPER_CASE): str.split, a client's method
            for arg in [*node.args, *(k.value for k in node.keywords)]:
                used = {n.id for n in ast.walk(arg) if isinstance(n, ast.Name)}
                attrs = {n.attr for n in ast.walk(arg) if isinstance(n, ast.Attribute)}
                if used & errors or attrs & {"message", "args"}:
                    found.append(f"line {node.lineno}: {ast.unparse(node)[:80]}")
    return found


def test_no_regex_reads_an_error():
    offenders = {str(path.relative_to(SRC)): found for path in sorted(SRC.rglob("*.py"))
                 if (found := regex_reads_of_errors(path.read_text()))}
    assert offenders == {}


def test_the_rule_catches_the_old_regexes():  # the three patterns this change removed
    old = '''
import re
_FIELD = re.compile(r"^([a-z_]+): ")
def option_name(message: str) -> str:
    return _FIELD.sub(lambda m: m.group(1), message, count=1)
def handler(request, exc: InvalidInput):
    match = _FIELD.match(str(exc))
def scenario_file_error(source, exc: InvalidInput):
    return _FIELD.sub(lambda m: m.group(1), str(exc), count=1)
'''
    assert len(regex_reads_of_errors(old)) == 3
