"""The task schema (momas.schema): one declaration, checked by an independent JSON Schema library, and
every surface (CLI, web API, scenario files) agreeing with it."""

import dataclasses
import json
import re
from importlib import resources

import pytest
from jsonschema import Draft202012Validator

from conftest import momas_in_process
from momas.api import resolve
from momas.errors import InvalidInput
from momas.scenario_files import load_scenario_file
from momas.schema import TaskRequest, task_json_schema
from web_helpers import cli_json, client, wait_done  # noqa: F401 (client: a fixture)

# The option names of the command line's contract (issue 2): they must not change.
CLI_OPTIONS = {"scenario": "--scenario", "target_mm": "--target", "base": "--base", "joints_q": "--joints",
               "steps": "--steps", "broken_joints": "--broken-joints", "broken_base": "--broken-base", "compat": "--compat",
               "tolerance_mm": "--tolerance", "max_rounds": "--max-rounds", "robot": "--robot",
               "step_policy": "--step-policy", "min_steps": "--min-steps", "escapes": "--escapes", "seed": "--seed",
               "fault_round": "--fault-round", "silent_fault": "--silent-fault",
               "target_orientation_deg": "--target-orientation", "orientation_weight_mm_per_deg": "--orientation-weight",
               "trajectory": "--trajectory", "trajectory_params": "--trajectory-params", "clearance_mm": "--clearance-mm"}
OLD_WEB_NAMES = {"target": "target_mm", "joints": "joints_q", "tolerance": "tolerance_mm",
                 "target_orientation": "target_orientation_deg", "orientation_weight": "orientation_weight_mm_per_deg"}
SCENARIO_FILES = sorted(p for folder in (resources.files("momas.scenarios"),
                                         resources.files("momas.scenarios").joinpath("examples"))
                        for p in folder.iterdir() if p.name.endswith(".yaml"))


@pytest.fixture(scope="module")
def schema():
    return task_json_schema()


def test_the_schema_is_valid_json_schema_2020_12(schema):
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    Draft202012Validator.check_schema(schema)  # raises SchemaError otherwise


def test_every_property_has_a_description_examples_and_its_default(schema):
    fields = {f.name: f for f in dataclasses.fields(TaskRequest)}
    assert list(schema["properties"]) == list(fields)
    for name, prop in schema["properties"].items():
        assert prop["description"].strip() and prop["examples"], name
        if fields[name].default is not dataclasses.MISSING:
            assert "default" in prop, name
        if re.search(r"_(mm|deg|mm_per_deg)$", name):
            assert prop["x-unit"], name  # units stated


def test_each_property_example_validates_against_the_schema(schema):
    validator = Draft202012Validator(schema)
    for name, prop in schema["properties"].items():
        for example in prop["examples"]:
            assert not list(validator.iter_errors({name: example})), name
            TaskRequest(**{name: example})  # and the declaration takes it too
    assert list(validator.iter_errors({"tolerance_mm": 0})) and list(validator.iter_errors({"colour": 1}))


def test_the_cli_options_keep_their_names_and_take_their_help_from_the_schema(schema):
    assert {name: p["x-cli-option"] for name, p in schema["properties"].items() if "x-cli-option" in p} == CLI_OPTIONS
    def words(text: str) -> str:  # argparse wraps lines at spaces and after hyphens ("success-" "rule")
        return re.sub(r"-\s+", "-", " ".join(text.split()))

    usage = words(momas_in_process("run", "--help").stdout)
    for name, option in CLI_OPTIONS.items():
        assert option in usage
        assert words(schema["properties"][name]["description"]) in usage, name


def test_momas_schema_json_is_what_the_web_api_serves(client):
    proc = momas_in_process("schema", "--json")
    assert proc.returncode == 0
    assert json.loads(proc.stdout) == client.get("/api/schema/task").json()


def test_momas_schema_prints_a_table_of_the_fields(schema):
    proc = momas_in_process("schema")
    assert proc.returncode == 0
    lines = proc.stdout.splitlines()
    assert lines[0].split()[:2] == ["field", "(web"]
    rows = {line.split()[0]: line.split() for line in lines[1:] if line.strip() and not line.startswith("deprecated")}
    assert list(rows) == list(schema["properties"])
    assert rows["fault_round"][1:3] == ["--fault-round", "faults.round"]
    assert rows["tolerance_mm"][1:5] == ["--tolerance", "tolerance_mm", "mm", "1"]
    assert "tolerance -> tolerance_mm" in lines[-2] and "--max-iterations -> --max-rounds" in lines[-1]


def test_the_schema_defaults_are_what_momas_run_uses(schema, client):
    # The command line with every option given at the schema's default runs as with none.
    given = []
    for name, prop in schema["properties"].items():
        option, default = prop.get("x-cli-option"), prop.get("default")
        if option and default not in (None, False, []):
            given += [option, ",".join(map(str, default)) if isinstance(default, list) else str(default)]
    plain = cli_json("--scenario", "2")
    assert cli_json("--scenario", "2", *given) == plain
    # The web API with a body of every default runs as the command line.
    # (max_rounds aside: a web task's round limit is at most MAX_WEB_ROUNDS, below the CLI's default)
    body = {name: prop["default"] for name, prop in schema["properties"].items()
            if "default" in prop and name != "max_rounds"}
    status = wait_done(client, client.post("/api/tasks", json={**body, "scenario": 2}).json()["id"])
    assert status["result"] == plain
    assert plain["status"] == "reached" and plain["step_policy"] == "composed"  # normal mode's default (issue 20)
    fixed = cli_json("--scenario", "2", "--step-policy", "fixed")
    assert (fixed["iterations"], round(fixed["error_mm"], 4)) == (1084, 3.4595)  # the thesis's footsteps (issue 11)


def test_the_old_web_names_are_still_accepted(client):
    old = {"target": [-330, -630, 1080], "joints": [0, 10, 20, 0, 0, 0], "tolerance": 2.5,
           "target_orientation": [0, 90, 0], "orientation_weight": 2, "max_rounds": 40}
    new = {OLD_WEB_NAMES.get(k, k): v for k, v in old.items()}
    assert TaskRequest(**old) == TaskRequest(**new)
    results = [wait_done(client, client.post("/api/tasks", json=body).json()["id"])["result"] for body in (old, new)]
    assert results[0] == results[1] and results[0]["tolerance_mm"] == 2.5


@pytest.mark.parametrize("field, option, value, file_key, file_text", [
    ("tolerance_mm", "--tolerance", "0", "tolerance_mm", "tolerance_mm: 0"),
    ("fault_round", "--fault-round", "0", "faults.round", "faults: {joints: [2], round: 0}"),
    ("max_rounds", "--max-rounds", "-1", "max_rounds", "max_rounds: -1"),
    ("steps", "--steps", "1,0,1", "steps", "steps: [1, 0, 1]"),
])
def test_a_bad_value_is_named_as_each_surface_calls_the_field(client, tmp_path, field, option, value, file_key,
                                                              file_text):
    extra = ["--broken-joints", "2"] if field == "fault_round" else []
    proc = momas_in_process("run", "--scenario", "1", option, value, *extra)
    assert proc.returncode == 2 and proc.stderr.startswith(f"momas run: error: {option}: must be "), proc.stderr
    body = {"scenario": 1, field: [float(v) for v in value.split(",")] if "," in value else int(value)}
    detail = client.post("/api/tasks", json={**body, "broken_joints": [2]}).json()["detail"][0]
    assert detail["loc"] == ["body", field] and detail["msg"].startswith(f"{field}: must be ")
    path = tmp_path / "bad.yaml"
    path.write_text(f"scenario: 1\n{file_text}\n")
    proc = momas_in_process("run", "--scenario-file", str(path))
    assert proc.returncode == 2
    assert proc.stderr.startswith(f"momas run: error: --scenario-file: {path}: {file_key}: must be "), proc.stderr


def test_a_cross_field_error_of_a_file_names_its_key(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("scenario: 1\nfaults: {round: 5}\n")
    proc = momas_in_process("run", "--scenario-file", str(path))
    assert proc.returncode == 2 and f"{path}: faults.round: name the broken parts" in proc.stderr, proc.stderr


@pytest.mark.parametrize("path", SCENARIO_FILES, ids=lambda p: p.name)
def test_every_shipped_scenario_file_validates(schema, path):
    request = load_scenario_file(path)
    resolve(request)
    as_json = json.loads(json.dumps(dataclasses.asdict(request)))
    assert not list(Draft202012Validator(schema).iter_errors(as_json))


def test_construction_checks_each_field_and_names_it():
    with pytest.raises(InvalidInput, match=r"^scenario: must be an integer in 1\.\.5, got 9$"):
        TaskRequest(scenario=9)
    with pytest.raises(InvalidInput, match="^broken_joints: "):
        TaskRequest(scenario=1, broken_joints=(True,))
    with pytest.raises(InvalidInput, match="^colour: unknown field"):
        TaskRequest(scenario=1, colour="red")
    with pytest.raises(InvalidInput, match="^max_rounds: "):
        dataclasses.replace(TaskRequest(scenario=1), max_rounds=-1)  # replace validates too
