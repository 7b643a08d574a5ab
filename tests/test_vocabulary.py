"""The vocabulary of docs/cli.md: the deprecated names still work, each warning once, naming the new
word (a DeprecationWarning in Python, one stderr line on the command line), and give the same task
as the new name."""

import json
from pathlib import Path

import pytest

import momas

from conftest import momas_in_process

from momas.api import run_task
from momas.cli.main import build_parser
from momas.result import result_json
from momas.scenario_files import load_scenario_file
from momas.errors import InvalidInput
from momas.experiments.vary import check_vary
from momas.schema import TaskRequest, task_json_schema
from momas.web.schemas import SweepBody, TaskBody

ROBOTS = Path(__file__).parent / "robots"

# (deprecated keyword, its field, a value): the Python keywords / web and file fields.
RENAMED_FIELDS = [
    ("max_iterations", "max_rounds", 7),
    ("fail_joints", "broken_joints", (3, 4)),
    ("fail_base", "broken_base", True),
    ("fault_at_round", "fault_round", 20),
    ("joints_deg", "joints_q", (0, 10, 20, 0, 0, 0)),
]
# (deprecated option, its option, its value or None for a flag, the field).
RENAMED_OPTIONS = [
    ("--max-iterations", "--max-rounds", "0", "max_rounds"),
    ("--fail-joints", "--broken-joints", "3,4", "broken_joints"),
    ("--fail-base", "--broken-base", None, "broken_base"),
    ("--fault-at", "--fault-round", "2", "fault_round"),
]


@pytest.mark.parametrize("old, new, value", RENAMED_FIELDS)
def test_a_deprecated_keyword_warns_and_sets_its_field(old, new, value):
    with pytest.warns(DeprecationWarning, match=f"^{old} is deprecated: use {new} ") as caught:
        request = TaskRequest(scenario=1, **{old: value})
    assert len([w for w in caught if issubclass(w.category, DeprecationWarning)]) == 1
    assert request == TaskRequest(scenario=1, **{new: value})


@pytest.mark.parametrize("old, new, value", RENAMED_FIELDS)
def test_a_deprecated_web_field_warns_and_sets_its_field(old, new, value):
    with pytest.warns(DeprecationWarning, match=f"^{old} is deprecated: use {new} "):
        body = TaskBody(scenario=1, **{old: value})
    assert getattr(body, new) == value


@pytest.mark.parametrize("old, new, value", RENAMED_FIELDS)
def test_the_json_schema_lists_the_deprecated_name(old, new, value):
    properties = task_json_schema()["properties"]
    assert old not in properties and old in properties[new]["x-deprecated-names"]


@pytest.mark.parametrize("old, new, value, field", RENAMED_OPTIONS)
def test_a_deprecated_run_option_warns_once_on_stderr(old, new, value, field):
    args = [old] if value is None else [old, value]
    if field == "fault_round":  # a fault round needs a broken part
        args += ["--broken-joints", "3"]
    proc = momas_in_process("run", "--scenario", "2", "--compat", "thesis", "--max-rounds", "3", *args, "--json")
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.splitlines() == [f"momas: warning: {old} is deprecated: use {new} (docs/cli.md, Vocabulary)"]
    new_args = [new] if value is None else [new, value]
    new_args += args[2:]
    same = momas_in_process("run", "--scenario", "2", "--compat", "thesis", "--max-rounds", "3", *new_args, "--json")
    assert same.stderr == "" and json.loads(same.stdout) == json.loads(proc.stdout)


def test_the_sweep_takes_max_iterations_with_a_warning(capsys):
    args = build_parser().parse_args(["sweep", "--out", "x", "--max-iterations", "12"])
    assert args.max_rounds == 12
    assert "--max-iterations is deprecated: use --max-rounds" in capsys.readouterr().err


def test_bench_takes_fail_joints_with_a_warning(capsys):
    args = build_parser().parse_args(["bench", "--solve", "2", "--fail-joints", "3"])
    assert args.broken_joints == (3,)
    assert "--fail-joints is deprecated: use --broken-joints" in capsys.readouterr().err


def test_the_web_sweep_takes_max_iterations_with_a_warning():
    with pytest.warns(DeprecationWarning, match="^max_iterations is deprecated: use max_rounds "):
        body = SweepBody(max_iterations=30)
    assert body.max_rounds == 30


@pytest.mark.parametrize("old, new, value", RENAMED_FIELDS)
def test_a_sweep_varies_a_deprecated_field_under_its_new_name(old, new, value):
    with pytest.warns(DeprecationWarning, match=f"^{old} is deprecated: use {new} "):
        vary = check_vary([(old, [value])])
    assert vary == ((new, (value,)),)


def test_a_scenario_file_takes_faults_at_round_with_a_warning(tmp_path):
    path = tmp_path / "old.yaml"
    path.write_text("scenario: 1\nfaults: {joints: [3], at_round: 5}\n")
    with pytest.warns(DeprecationWarning, match="^faults.at_round is deprecated: use faults.round "):
        request = load_scenario_file(path)
    assert request.fault_round == 5 and request.broken_joints == (3,)


# The scenario file's top-level keys (the fault fields are the `faults` nest's: faults.round below).
FILE_KEYS_RENAMED = [field for field in RENAMED_FIELDS if field[1] not in ("broken_joints", "broken_base", "fault_round")]


@pytest.mark.parametrize("old, new, value", FILE_KEYS_RENAMED)
def test_a_scenario_file_takes_a_deprecated_key_with_a_warning(tmp_path, old, new, value):
    path = tmp_path / "old.yaml"
    given = list(value) if isinstance(value, tuple) else value
    path.write_text(f"scenario: 1\n{old}: {json.dumps(given)}\n")
    with pytest.warns(DeprecationWarning, match=f"^{old} is deprecated: use {new} "):
        request = load_scenario_file(path)
    assert getattr(request, new) == value


def test_the_result_keeps_the_deprecated_fault_round_key_beside_the_new_one():
    data = result_json(run_task(TaskRequest(scenario=2, compat="thesis", max_rounds=8, broken_joints=(3,),
                                            fault_round=4)))
    assert data["fault_timing"]["round"] == data["fault_timing"]["at_round"] == 4
    assert data["faults"]["events"] == [{"part": "joint3", "round": 4, "silent": False, "source": "scheduled"}]


def test_the_result_keeps_joints_deg_beside_joints_q_and_the_units_say_which():
    data = momas.run(robot=str(ROBOTS / "user_dh_prismatic.yaml"), target_mm=(900, 300, 700), max_rounds=30).to_json()
    assert data["joints_deg"] == data["joints_q"] and data["joint_units"] == ["deg", "mm", "deg"]


def test_controller_solve_takes_joints_deg_with_a_warning():
    controller = momas.Controller("planar3", max_rounds=40)
    with pytest.warns(DeprecationWarning, match="^joints_deg is deprecated: use joints_q "):
        old = controller.solve((500, 200, 300), joints_deg=(10, 20, 30))
    new = controller.solve((500, 200, 300), joints_q=(10, 20, 30))
    assert old.to_json() == new.to_json() and old.to_json()["joints_q"] != [10, 20, 30]


def test_the_summary_counts_moves_in_normal_mode_and_the_thesis_iterations_in_thesis_mode():
    normal = momas_in_process("run", "--scenario", "2", "--step-policy", "fixed", "--max-rounds", "17")
    thesis = momas_in_process("run", "--scenario", "2", "--compat", "thesis", "--max-rounds", "17")
    assert normal.stdout.splitlines()[0] == "scenario 2: max_iterations after 17 moves"
    assert thesis.stdout.splitlines()[0] == "scenario 2 (thesis-compatible): max_iterations after 17 iterations"


def test_a_sweep_folder_from_before_the_vocabulary_is_resumed(tmp_path):
    from momas.experiments.sweep import SweepSettings, _check_settings

    settings = SweepSettings(compat="thesis")
    old = {("max_iterations" if key == "max_rounds" else key): value for key, value in settings.to_json().items()}
    (tmp_path / "sweep.json").write_text(json.dumps(old))
    _check_settings(tmp_path, settings)  # the same settings under the old name: no refusal
    (tmp_path / "sweep.json").write_text(json.dumps({**old, "max_iterations": 5}))
    with pytest.raises(InvalidInput, match="max_rounds=5"):
        _check_settings(tmp_path, settings)
