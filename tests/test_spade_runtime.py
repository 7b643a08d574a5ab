"""The spade runtime in one process (its own XMPP server, SPADE's container): same results as direct."""

import json
from importlib import resources

import pytest

from conftest import momas, momas_in_process
from momas.api import TaskRequest, build_agents, resolve, result_json, run_task
from momas.experiments.fault_cases import FAULT_CASES
from momas.runtime.options import RuntimeOptions
from momas.scenario_files import load_scenario_file
from momas.trace import trace_text

# Generous: a machine shared by many jobs must not turn a slow answer into a lost agent here.
PATIENT = RuntimeOptions(deadline_ms=20_000)
BLOCKED = resources.files("momas.scenarios").joinpath("examples/blocked_path.yaml")


def without_runtime(result):
    data = result_json(result)
    return data.pop("runtime"), data


@pytest.mark.spade
@pytest.mark.parametrize("compat", [None, "thesis"])
def test_the_15_thesis_cases_give_the_direct_results(compat):
    for scenario in (1, 2, 3, 4, 5):
        for fault in FAULT_CASES:
            request = TaskRequest(scenario=scenario, compat=compat, **fault.request_fields)
            direct = run_task(request)
            spade = run_task(request, "spade", options=PATIENT)
            case = f"scenario {scenario}, fault {fault.key}, compat {compat}"
            assert without_runtime(direct) == ("direct", without_runtime(spade)[1]), case
            assert without_runtime(spade)[0] == "spade"
            assert trace_text(spade) == trace_text(direct), case
            assert spade.lost_agents == []


@pytest.mark.spade
def test_cfp_carries_the_task_terms_and_messages_match_direct():
    request = TaskRequest(scenario=3, compat="thesis", max_rounds=4)
    seen = {"direct": [], "spade": []}
    run_task(request, observer=seen["direct"].append)
    run_task(request, "spade", seen["spade"].append, PATIENT)

    def exchange(messages):
        return sorted((m.content.get("round", 0), m.performative.value, m.sender, tuple(m.receivers),
                       json.dumps(m.content, sort_keys=True)) for m in messages)

    assert exchange(seen["spade"]) == exchange(seen["direct"])
    (cfp,) = [m for m in seen["spade"] if m.performative.value == "cfp"]
    assert cfp.content["task"]["compat"] == "thesis"
    assert cfp.content["task"]["robot"]["name"] == "robuter_ulm"


@pytest.mark.slow
def test_bad_runtime_options_exit_2(tmp_path):
    for args, field in [(["--runtime", "jade"], "--runtime"), (["--deadline-ms", "0"], "--deadline-ms"),
                        (["--runtime", "spade", "--xmpp", "nohost"], "--xmpp"),
                        (["--xmpp", "localhost:5222"], "--xmpp"),
                        (["--runtime", "spade", "--remote-agents", "joint1"], "--remote-agents")]:
        sniff = tmp_path / "s.jsonl"
        proc = momas_in_process("run", "--scenario", "1", *args, "--sniff", str(sniff))
        assert proc.returncode == 2, (args, proc.stderr)
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and field in lines[0], proc.stderr
        assert list(tmp_path.iterdir()) == []


@pytest.mark.spade
def test_sniffer_with_both_runtimes(tmp_path):
    records = {}
    for runtime in ("direct", "spade"):
        path = tmp_path / f"{runtime}.jsonl"
        proc = momas("run", "--scenario", "1", "--compat", "thesis", "--max-rounds", "5", "--runtime", runtime,
                     "--sniff", str(path), "--json")
        assert proc.returncode == 0, proc.stderr
        assert json.loads(proc.stdout)["runtime"] == runtime
        records[runtime] = [json.loads(line) for line in path.read_text().splitlines()]
    for runtime, rows in records.items():
        # Per round: INFORM (+ CFP in round 1), 7 answers, ACCEPT to the winner and, if others
        # proposed, one REJECT to them (FIPA: not to those that refused); then the End (CANCEL).
        proposers = {r: {row["sender"] for row in rows if row["performative"] == "propose" and row["round"] == r}
                     for r in range(1, 6)}
        for r in range(1, 6):
            (accept,) = [row for row in rows if row["performative"] == "accept-proposal" and row["round"] == r]
            rejects = [row for row in rows if row["performative"] == "reject-proposal" and row["round"] == r]
            assert [set(row["receivers"]) for row in rejects] == \
                ([proposers[r] - set(accept["receivers"])] if len(proposers[r]) > 1 else []), (runtime, r)
        assert len(rows) == 1 + 5 * (1 + 7 + 1) + sum(len(p) > 1 for p in proposers.values()) + 1, runtime
        assert {r["conversation_id"] for r in rows} == {rows[0]["conversation_id"]}
        assert rows[0]["performative"] == "inform" and rows[0]["receivers"][0] == "joint1"
        assert rows[-1]["performative"] == "cancel" and rows[-1]["round"] == 5
        assert all(set(r) >= {"t_s", "sender", "receivers", "performative", "content"} for r in rows)
        times = [r["t_s"] for r in rows]
        assert times == sorted(times)

    def per_round(rows):
        return sorted((r["round"], r["performative"], r["sender"], r["receivers"],
                       json.dumps(r["content"], sort_keys=True)) for r in rows)

    assert per_round(records["spade"]) == per_round(records["direct"])
    view = momas_in_process("sniff", str(tmp_path / "spade.jsonl"), "--rounds", "2-3")
    assert view.returncode == 0, view.stderr
    text = view.stdout
    assert "--- round 2" in text and "--- round 3" in text and "round 4" not in text and "round 1 " not in text
    assert text.count("PROPOSE") + text.count("REFUSE") == 14 and text.count("ACCEPT-PROPOSAL") == 2
    assert text.splitlines()[0].split()[:2] == ["supervisor", "joint1"]
    bad = momas_in_process("sniff", str(tmp_path / "spade.jsonl"), "--rounds", "3-2")
    assert bad.returncode == 2 and "--rounds" in bad.stderr


def test_a_robot_document_rebuilds_the_same_model_through_json():
    from dataclasses import replace

    from momas.robot.document import model_from_document, robot_document
    from momas.robot.catalog import load_robot

    for model in (load_robot(), load_robot("planar3"), load_robot("kuka_iiwa14"), load_robot("synthetic:12"),
                  resolve(TaskRequest(scenario=1, compat="thesis")).model):
        assert (model_from_document(json.loads(json.dumps(robot_document(model))))
                == replace(model, source=None, motion_limits=None))


def test_a_contractor_that_missed_the_cfp_says_so_and_serves_once_it_has_it():
    from momas.acl.message import Performative
    from momas.control.contract_terms import KinematicsPool
    from momas.runtime.spade.desks import ContractorDesk

    task = resolve(TaskRequest(scenario=1, compat="thesis", max_rounds=3))
    supervisor, _ = build_agents(task)
    inform, cfp = supervisor.start()
    desk = ContractorDesk("joint2", KinematicsPool())
    assert desk.deliver(inform) == [] and desk.status()["doing"] == "idle"  # round 1: the CFP follows
    (answer,) = desk.deliver(cfp)
    assert answer.sender == "joint2" and answer.in_reply_to == "round-1"
    assert desk.status()["doing"] == f"serving task {cfp.conversation_id} round 1"
    # A new life of the agent (restarted) gets round 2 of a task it does not know.
    reborn = ContractorDesk("joint2", KinematicsPool())
    later = type(inform)(inform.performative, "supervisor", inform.receivers, inform.conversation_id,
                         {**inform.content, "round": 2}, reply_with="round-2")
    (reply,) = reborn.deliver(later)
    assert reply.performative is Performative.NOT_UNDERSTOOD and reply.in_reply_to == "round-2"
    again = type(cfp)(cfp.performative, "supervisor", ("joint2",), cfp.conversation_id,
                      {**cfp.content, "round": 2}, reply_with="round-2")
    (answer,) = reborn.deliver(again)
    assert answer.performative in (Performative.PROPOSE, Performative.REFUSE) and answer.in_reply_to == "round-2"
    end = type(cfp)(Performative.CANCEL, "supervisor", ("joint2",), cfp.conversation_id, {"status": "stalled"})
    assert reborn.deliver(end) == [] and reborn.status()["doing"] == "idle"


@pytest.mark.spade
def test_moving_target_and_obstacles_give_the_direct_results():
    """The system agents (target localisation, perception) run on the spade runtime too."""
    cases = {"circle": TaskRequest(target_mm=(700, 0, 900), joints_q=(0, 45, 45, 0, 0, 0), trajectory="circle",
                                   trajectory_params={"radius": 200, "speed": 5, "rounds": 30}),
             "blocked path": load_scenario_file(BLOCKED),
             "table reach": load_scenario_file(BLOCKED.with_name("table_reach.yaml"))}
    for case, request in cases.items():
        direct = run_task(request)
        spade = run_task(request, "spade", options=PATIENT)
        assert without_runtime(direct) == ("direct", without_runtime(spade)[1]), case
        assert trace_text(spade) == trace_text(direct), case
        assert spade.lost_agents == []
        if case == "blocked path":
            assert result_json(spade)["obstacles"] == {"count": 1, "collisions": 0}
    assert result_json(spade)["collisions"] == 0  # the table: the CFP's scene, the robot document's shapes


def test_contractors_rebuilt_from_the_terms_move_a_prismatic_joint_by_the_translation_step():
    from pathlib import Path

    from momas.control.contract_terms import KinematicsPool, contract_terms, contractor_from_terms

    robot = str(Path(__file__).with_name("robots") / "user_dh_prismatic.yaml")
    task = resolve(TaskRequest(target_mm=(300.0, 100.0, 700.0), robot=robot, steps=(2.0, 5.0, 1.0)))
    assert task.model.prismatic_joints == {1}
    terms = json.loads(json.dumps(contract_terms(task)))  # as it travels in the round-1 CFP
    _, in_process = build_agents(task)
    for agent in in_process:
        remote = contractor_from_terms(agent.name, terms, KinematicsPool())
        assert remote.steps == agent.steps, agent.name
    lift = contractor_from_terms("joint2", terms, KinematicsPool())
    assert lift.steps.joint_step(1) == 5.0  # mm, not 2 deg in radians
