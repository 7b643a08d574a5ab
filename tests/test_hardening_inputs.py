"""Issue 24, the second hardening campaign: every file and value a user gives is bounded, typed and
answered in one line naming the field (InvalidInput: exit 2 on the command line, 422 on the web).

Each case here failed before its fix: a hang (YAML alias bombs), a traceback (deep nesting, huge
integers, tiny periods, odd `units`, odd `package://` paths, 2-component axes, huge circles) or an
input taken as it was (unknown obstacle keys, nothing able to move, magnitudes near 1e300)."""

from __future__ import annotations

import textwrap
from dataclasses import replace
from pathlib import Path

import pytest

from momas.api import resolve
from momas.cli.main import main
from momas.errors import InvalidInput, RobotFileError
from momas.limits import MAX_LENGTH_MM, MAX_ROUNDS
from momas.robot.catalog import load_robot
from momas.scenario_files import load_scenario_file
from momas.schema import TaskRequest, task_json_schema
from factories import make_task
from web_helpers import client  # noqa: F401 (a fixture)

ROBOTS = Path(__file__).parent / "robots"
ROBOT_DH = (ROBOTS / "user_dh_prismatic.yaml").read_text()


def alias_bomb() -> str:
    """A YAML value of a few hundred bytes that is 9**9 numbers if its aliases are followed (the
    "billion laughs"): a list of nine lists, each of nine aliases of the one before."""
    levels = ["&a [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    levels += [f"&{name} [{', '.join([f'*{prev}'] * 9)}]" for prev, name in zip("abcdefgh", "bcdefghi")]
    return f"[{', '.join(levels)}]"


def scenario_error(tmp_path, text: str) -> str:
    path = tmp_path / "s.yaml"
    path.write_text(text)
    with pytest.raises(InvalidInput) as caught:
        request = load_scenario_file(path)
        resolve(request)
    message = str(caught.value)
    assert "\n" not in message
    return message


def robot_error(tmp_path, text: str, name: str = "r.yaml") -> str:
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(RobotFileError) as caught:
        load_robot(path)
    message = str(caught.value)
    assert "\n" not in message
    return message


# --- YAML: aliases, duplicate keys, nesting, huge integers ---------------------------------------

@pytest.mark.parametrize("text", ["scenario: 1\nseed: {}", "scenario: 1\ntolerance_mm: {}", "target_mm: {}",
                                  "target_mm: [600, 0, 900]\ntrajectory: {{type: circle, centre: {}}}",
                                  "scenario: 1\nobstacles: [{{sphere: {{centre_mm: [0, 0, 0], radius_mm: {}}}}}]"])
def test_scenario_file_with_aliases_is_refused_at_once(tmp_path, text):
    message = scenario_error(tmp_path, text.format(alias_bomb()) + "\n")
    assert "scenario_file" in message and "aliases" in message and "line" in message


@pytest.mark.parametrize("change", [("name: user_dh_prismatic", "name: {}"), ("alpha: 0.3", "alpha: {}"),
                                    ("name: turret", "name: {}")])
def test_robot_file_with_aliases_is_refused_at_once(tmp_path, change):
    message = robot_error(tmp_path, ROBOT_DH.replace(change[0], change[1].format(alias_bomb())))
    assert "aliases" in message


@pytest.mark.parametrize("text, key", [("scenario: 1\nseed: 1\nseed: 2\n", "seed"),
                                       ("scenario: 1\nbase: {x_mm: 1, x_mm: 2}\n", "x_mm")])
def test_duplicate_keys_are_refused(tmp_path, text, key):
    message = scenario_error(tmp_path, text)
    assert "duplicate key" in message and repr(key) in message and "line" in message


def test_robot_file_duplicate_keys_are_refused(tmp_path):
    message = robot_error(tmp_path, ROBOT_DH.replace("name:", "name: twice\nname:", 1))
    assert "duplicate key 'name'" in message


@pytest.mark.parametrize("opening, closing", [("[", "]"), ("{a: ", "}")])
def test_deep_nesting_is_refused(tmp_path, opening, closing):
    depth = 5000
    message = scenario_error(tmp_path, f"scenario: 1\ntarget_mm: {opening * depth}1{closing * depth}\n")
    assert "nested deeper than" in message
    message = robot_error(tmp_path, ROBOT_DH + f"\nextra: {opening * depth}1{closing * depth}\n")
    assert "nested deeper than" in message


@pytest.mark.parametrize("key", ["seed", "max_rounds", "escapes"])
def test_a_5000_digit_integer_is_refused(tmp_path, key):
    message = scenario_error(tmp_path, f"scenario: 1\n{key}: {'9' * 5000}\n")
    assert "digits" in message and len(message) < 300


def test_yaml_that_loaded_before_still_loads(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("scenario: 1\nbase: {<<: {x_mm: 10}, y_mm: 20}  # a merge key without an alias\nseed: 7\n")
    request = load_scenario_file(path)
    assert request.base == (10, 20, 0) and request.seed == 7


def test_user_yaml_files_shipped_still_load():
    examples = Path(__file__).parents[1] / "src/momas/scenarios/examples"
    for path in sorted(examples.glob("*.yaml")):
        resolve(load_scenario_file(path))
    for path in [*ROBOTS.glob("*.yaml"), *ROBOTS.glob("*.urdf")]:
        load_robot(path)
    for name in ("robuter_ulm", "planar3", "kuka_iiwa14"):
        load_robot(name)


# --- Scenario values: ranges, unknown keys, nothing can move --------------------------------------

@pytest.mark.parametrize("text, field", [
    ("target_mm: [1.0e+300, 0, 900]", "target_mm"),
    ("scenario: 1\nbase: {x_mm: 1.0e+300}", "base"),
    ("scenario: 1\nsteps: [1, 1.0e+300, 1]", "steps"),
    ("scenario: 1\nmin_steps: [1.0e-4, 1.0e+300, 1.0e-4]", "min_steps"),
    ("scenario: 1\norientation_weight_mm_per_deg: 1.0e+300", "orientation_weight_mm_per_deg"),
    ("scenario: 1\ntarget_orientation_deg: [1.0e+300, 0, 0]", "target_orientation_deg"),
    ("scenario: 1\ntolerance_mm: 1.0e+300", "tolerance_mm"),
    ("scenario: 1\njoints_q: [1.0e+300, 0, 0, 0, 0, 0]", "joints_q"),
    ("scenario: 1\nmax_rounds: 100000001", "max_rounds"),
    ("scenario: 1\nseed: 18446744073709551616", "seed"),
    ("scenario: 1\nescapes: 100000001", "escapes"),
    ("scenario: 1\nfaults: {joints: [3], round: 100000001}", "faults.round"),
    ("target_mm: [.nan, 0, 0]", "target_mm"),
    ("scenario: 1\nsteps: [1, .inf, 1]", "steps"),
])
def test_scenario_numbers_out_of_their_range_are_refused(tmp_path, text, field):
    message = scenario_error(tmp_path, text + "\n")
    assert f": {field}: must be" in message


@pytest.mark.parametrize("params, key", [
    ("{type: sine, period: 1.0e-320}", "period"),
    ("{type: sine, period: 1.0e+300}", "period"),
    ("{type: line, speed: 1.0e+300}", "speed"),
    ("{type: circle, radius: 1.0e+300}", "radius"),
    ("{type: line, direction: [1.0e+300, 1.0e+300, 0]}", "direction"),
    ("{type: line, centre: [1.0e+300, 0, 0]}", "centre"),
    ("{type: sine, amplitude: 1.0e+300}", "amplitude"),
    ("{type: line, rounds: 100000001}", "rounds"),
])
def test_trajectory_parameters_out_of_their_range_are_refused(tmp_path, params, key):
    message = scenario_error(tmp_path, f"target_mm: [600, 0, 900]\ntrajectory: {params}\n")
    assert f"trajectory_params: {key}: must be" in message


@pytest.mark.parametrize("obstacle, where", [
    ("{circle: {centre_mm: [2000, 0], radius_mm: 300, colour: red}}", "obstacles[0].circle.colour"),
    ("{polygon: {points_mm: [[1000, 500], [1500, 500], [1500, 900]], height: 3}}", "obstacles[0].polygon.height"),
    ("{circle: {centre_mm: [1.0e+300, 1.0e+300], radius_mm: 1.0e+300}}", "obstacles[0].circle"),
    ("{circle: {centre_mm: [2000, 0], radius_mm: 1.0e+300}}", "obstacles[0].circle"),
    ("{polygon: {points_mm: [[1.0e+300, 500], [1500, 500], [1500, 900]]}}", "obstacles[0].polygon.points_mm"),
    ("{sphere: {centre_mm: [2000, 0, 500], radius_mm: 5.0e-324}}", "obstacles[0].sphere.radius_mm"),
    ("{box: {centre_mm: [2000, 0, 500], size_mm: [1.0e-300, 1, 1]}}", "obstacles[0].box.size_mm"),
    ("{cylinder: {centre_mm: [2000, 0, 500], radius_mm: 10, height_mm: 1.0e-310}}", "obstacles[0].cylinder.height_mm"),
])
def test_bad_obstacles_are_refused(tmp_path, obstacle, where):
    message = scenario_error(tmp_path, f"scenario: 1\nobstacles: [{obstacle}]\n")
    assert where in message, message


def test_every_joint_and_the_base_broken_is_refused_as_nothing_can_move(tmp_path):
    message = scenario_error(tmp_path, "scenario: 1\nfaults: {joints: [1, 2, 3, 4, 5, 6], base: true}\n")
    assert "broken_joints" in message and "nothing can move" in message
    # a fault later in the run, or one part left, is still a valid task
    make_task(scenario=1, broken_joints=(1, 2, 3, 4, 5, 6), broken_base=True, fault_round=5)
    make_task(scenario=1, broken_joints=(1, 2, 3, 4, 5, 6))
    arm = str(ROBOTS / "user_arm.urdf")  # a fixed base
    every_joint = tuple(range(1, load_robot(arm).n_joints + 1))
    with pytest.raises(InvalidInput, match="nothing can move"):
        make_task(target_mm=(300, 0, 300), robot=arm, broken_joints=every_joint)


def test_the_bounds_are_in_the_schema():
    props = task_json_schema()["properties"]
    assert props["max_rounds"]["maximum"] == MAX_ROUNDS
    target = props["target_mm"]["anyOf"][0]["items"]
    assert target["minimum"] == -MAX_LENGTH_MM and target["maximum"] == MAX_LENGTH_MM
    assert "maximum" in props["steps"]["items"] and "maximum" in props["seed"]
    assert "period" in props["trajectory_params"]["description"] and "1e+07" not in props["trajectory_params"]["description"]


def test_the_thesis_bounds_leave_the_thesis_scenarios_unchanged():
    for number in range(1, 6):
        make_task(scenario=number, compat="thesis")
        resolve(replace(TaskRequest(scenario=number), max_rounds=MAX_ROUNDS, seed=2 ** 32 - 1))


# --- Robot files -----------------------------------------------------------------------------------

@pytest.mark.parametrize("change, key", [
    (("units: {length: m, angle: rad}", "units: [m, rad]"), "units"),
    (("units: {length: m, angle: rad}", "units: {length: [m], angle: rad}"), "units.length"),
    (("units: {length: m, angle: rad}", "units: {length: m, angle: {a: 1}}"), "units.angle"),
])
def test_robot_units_of_the_wrong_type_are_refused(tmp_path, change, key):
    assert change[0] in ROBOT_DH
    message = robot_error(tmp_path, ROBOT_DH.replace(*change))
    assert f": {key}: must be" in message


@pytest.mark.parametrize("package, path", [("''", "x.urdf"), ("os", "x.urdf"), ("..", "x.urdf"),
                                           (".momas", "x.urdf"), ("momas.robots", "../../../etc/passwd"),
                                           ("momas", "/etc/passwd"), ("no_such_package_24", "x.urdf")])
def test_urdf_package_paths_are_resolved_safely(tmp_path, package, path):
    text = textwrap.dedent(f"""\
        name: p
        urdf: {{package: {package}, path: {path!r}}}
        base: {{type: fixed}}
        """)
    message = robot_error(tmp_path, text)
    assert "urdf." in message


def test_urdf_package_path_does_not_import_the_package(tmp_path, monkeypatch):
    package = tmp_path / "evil_package_24"
    package.mkdir()
    (package / "__init__.py").write_text("raise SystemExit('imported')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    message = robot_error(tmp_path, "name: p\nurdf: {package: evil_package_24, path: arm.urdf}\nbase: {type: fixed}\n")
    assert "urdf" in message and "arm.urdf" in message


def test_urdf_axis_with_two_components_is_refused(tmp_path):
    text = (ROBOTS / "user_arm.urdf").read_text()
    axis = text[text.index("<axis"):text.index(">", text.index("<axis")) + 1]
    message = robot_error(tmp_path, text.replace(axis, '<axis xyz="0 1"/>', 1), "a.urdf")
    assert ".axis: must be" in message


@pytest.mark.parametrize("attribute, value, key", [("upper", "1e300", ".limit: limits must be"),
                                                   ("xyz", "1e300 0 0", ".origin: xyz must be")])
def test_urdf_numbers_out_of_their_range_are_refused(tmp_path, attribute, value, key):
    text = (ROBOTS / "user_arm.urdf").read_text()
    start = text.index(f'{attribute}="')
    end = text.index('"', start + len(attribute) + 2)
    message = robot_error(tmp_path, text[:start] + f'{attribute}="{value}"' + text[end + 1:], "a.urdf")
    assert key in message


@pytest.mark.parametrize("change, key", [
    (("a: 0.05", "a: 1.0e+300"), "chain[0].a: must be"),
    (("d: 0.3", "d: 1.0e+300"), "chain[0].d: must be"),
    (("alpha: 0.3", "alpha: 1.0e+300"), "chain[2].alpha: must be"),
    (("limits: [-3, 3]", "limits: [-1.0e+300, 1.0e+300]"), "chain[0].limits: must be"),
    (("limits: [0.0, 0.5]", "limits: [0.0, 1.0e+300]"), "chain[1].limits: must be"),
    (("limits: [0.0, 0.5]", "limits: [0.0, 1001]"), "chain[1].limits: must be"),  # metres: past 1 km
    (("differential_drive}", "differential_drive, footprint_mm: [1.0e+300, 1.0e+300]}"), "base.footprint_mm: must be"),
    (("differential_drive}", "differential_drive, track_mm: 1.0e+300}"), "base.track_mm: must be"),
    (("mount_mm: [100, 50, 300]", "mount_mm: [1.0e+300, 0, 0]"), "mount_mm: must be"),
])
def test_robot_numbers_out_of_their_range_are_refused(tmp_path, change, key):
    assert change[0] in ROBOT_DH, change
    message = robot_error(tmp_path, ROBOT_DH.replace(*change, 1))
    assert key in message


# --- The command line and the web API --------------------------------------------------------------

@pytest.mark.parametrize("args, option", [
    (["--target", "600,0,900", "--trajectory", "sine", "--trajectory-params", "period=1e-320"], "period"),
    (["--target", "1e300,0,900"], "--target"),
    (["--scenario", "1", "--max-rounds", "9" * 5000], "--max-rounds"),
    (["--scenario", "1", "--fault-round", "100000001", "--broken-joints", "3"], "--fault-round"),
    (["--scenario", "1", "--orientation-weight", "1e300"], "--orientation-weight"),
])
def test_command_line_answers_one_line_exit_2(capsys, args, option):
    try:
        code = main(["run", *args])
    except SystemExit as exc:  # argparse's errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and option in err and len(err) < 400, err


@pytest.mark.parametrize("body, field", [
    ({"target_mm": [1e300, 0, 900]}, "target_mm"),
    ({"scenario": 1, "max_rounds": MAX_ROUNDS + 1}, "max_rounds"),
    ({"scenario": 1, "seed": 2 ** 64}, "seed"),
    ({"scenario": 1, "broken_joints": [3], "fault_round": MAX_ROUNDS + 1}, "fault_round"),
    ({"scenario": 1, "obstacles": [{"circle": {"centre_mm": [2000, 0], "radius_mm": 3, "colour": "red"}}]},
     "obstacles"),
    ({"target_mm": [600, 0, 900], "trajectory": "sine", "trajectory_params": {"period": 1e-320}},
     "trajectory_params"),
    ({"scenario": 1, "broken_joints": [1, 2, 3, 4, 5, 6], "broken_base": True}, "broken_joints"),
])
def test_web_api_answers_422_naming_the_field(client, body, field):  # noqa: F811 (the fixture)
    response = client.post("/api/tasks", json=body)
    assert response.status_code == 422, response.text
    detail = response.json()["detail"]
    assert detail[0]["loc"][:2] == ["body", field] and detail[0]["msg"].startswith(field), detail
    assert client.get("/api/health").json() == {"status": "ok"}
