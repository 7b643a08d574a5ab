"""Text summaries of a task's result, as `momas run` prints them and the web console logs them."""

from __future__ import annotations

import math

from momas.control.step_policies import EXACT_POLICIES
from momas.control.step_policy import MAX_MOVE
from momas.control.task import TaskResult
from momas.result import result_json
from momas.robot.catalog import DEFAULT_ROBOT
from momas.robot.workspace import reach_radius_mm, vertical_reach_mm


def result_summary(result: TaskResult, data: dict | None = None) -> str:
    """The summary of `result` (its JSON `data` if already built), with the reason when unreachable."""
    return "\n".join([summary_text(data if data is not None else result_json(result)), *reach_lines(result)])


def reach_lines(result: TaskResult) -> list[str]:
    """Why the target is out of reach (momas.robot.workspace), or nothing when it is not."""
    if result.status != "unreachable":
        return []
    model = result.task.model
    low, high = vertical_reach_mm(model)
    lines = [f"  reach      the effector's height spans [{max(low, 0.0):.2f}, {high:.2f}] mm; "
             f"the target is at {result.task.target_mm[2]:g} mm"]
    if not model.base.mobile:
        lines.append(f"  reach      the fixed base reaches {reach_radius_mm(model):.2f} mm from its origin")
    return lines


def summary_text(data: dict) -> str:
    """A short readable summary of a result JSON (momas.result.result_json)."""
    title = f"scenario {data['scenario']}" if data["scenario"] is not None else "target"
    mode = " (thesis-compatible)" if data["compat"] else ""
    unit = "deg" if data["base"]["theta_unit"] == "deg" else "(thesis units)"
    faults = []
    if data["faults"]["joints"]:
        faults.append("joints " + ", ".join(map(str, data["faults"]["joints"])))
    if data["faults"]["base"]:
        faults.append("base")
    j, t, r = data["steps"]
    lines = [
        f"{title}{mode}: {data['status']} after {_count_text(data)}",
        f"  error      {data['error_mm']:.4f} mm (initial {data['initial_error_mm']:.4f} mm, tolerance {data['tolerance_mm']:g} mm)",
        f"  target     ({', '.join(f'{v:g}' for v in data['target_mm'])}) mm",
        f"  effector   ({', '.join(f'{v:.4f}' for v in data['effector_mm'])}) mm",
        f"  joints     ({', '.join(f'{v:.4g}' for v in data.get('joints_q', data.get('joints_deg')))}) "
        f"{'deg' if set(data.get('joint_units', ['deg'])) == {'deg'} else '(' + ', '.join(data['joint_units']) + ')'}",
        f"  base       x {data['base']['x_mm']:.2f} mm, y {data['base']['y_mm']:.2f} mm, theta {data['base']['theta']:.4g} {unit}",
        # The exact policies size their own moves: the footsteps are not used, the largest move is.
        f"  moves      exact, at most {_max_move_text()} per round" if data.get("step_policy") in EXACT_POLICIES
        else f"  steps      joint {j:g} deg, translation {t:g} mm, rotation {r:g} {unit}",
        f"  faults     {', '.join(faults) if faults else 'none'}",
    ]
    operator = [e for e in data["faults"].get("events", ()) if e["source"] == "operator"]
    if operator:
        lines.append("  operator   " + ", ".join(f"{e['part']} broken from round {e['round']}"
                                                 f"{' (silent)' if e['silent'] else ''}" for e in operator))
    if data.get("lost_agents"):
        lines.append("  lost       " + ", ".join(_lost_text(a) for a in data["lost_agents"])
                     + " (missed a deadline; carried on without)")
    if data.get("degraded"):
        lines.append("  degraded   the task ran without some of its agents: not the whole roster's result")
    if data.get("robot") not in (None, DEFAULT_ROBOT):
        lines.insert(1, f"  robot      {data['robot']}")
    sim = data.get("simulator")
    if sim:
        lines.append(f"  simulator  {sim['backend']}: error {sim['error_mm']:.4f} mm measured in the simulator, "
                     f"{sim['moves_executed']} moves, {sim['settle_timeouts']} settle timeouts")
    lines.extend(_beyond_thesis_lines(data))
    return "\n".join(lines)


def _beyond_thesis_lines(data: dict) -> list[str]:
    """Summary lines of the features beyond the thesis, when they are on."""
    lines = []
    if data.get("step_policy") in EXACT_POLICIES:
        lines.append(f"  policy     {data['step_policy']} ({_EXACT_ROUNDS[data['step_policy']]})")
    elif "step_policy" in data:
        lines.append(f"  policy     {data['step_policy']} (min steps {', '.join(f'{v:g}' for v in data['min_steps'])})")
    if "escapes" in data:
        e = data["escapes"]
        lines.append(f"  escapes    {e['tried']} tried, {e['improved']} improved, {e['backtracked']} backtracked")
    if "fault_timing" in data:
        t = data["fault_timing"]
        lines.append(f"  fault at   round {t['round'] or 0}{' (silent)' if t['silent'] else ''}; "
                     f"detected: {_detected_text(t['detected'])}")
    elif data["faults"].get("detected"):  # silent faults injected by the operator
        lines.append(f"  detected   {_detected_text(data['faults']['detected'])}")
    if "orientation_error_deg" in data:
        lines.append(f"  orientation error {data['orientation_error_deg']:.4f} deg")
    if "tracking" in data:
        t = data["tracking"]
        lines.append(f"  tracking   {data['trajectory']}: RMS {t['rms_mm']:.3f} mm, max {t['max_mm']:.3f} mm over {t['rounds']} rounds")
    if "obstacles" in data:
        lines.append(f"  obstacles  {data['obstacles']['count']}, collisions {data['obstacles']['collisions']}")
    if "min_clearance_mm" in data:
        clearance = data["min_clearance_mm"]
        lines.append(f"  clearance  min {'-' if clearance is None else f'{clearance:.1f}'} mm (required "
                     f"{data['clearance_mm']:g} mm), collisions {data['collisions']}")
    return lines


_EXACT_ROUNDS = {"exact": "one proposal accepted a round", "composed": "a round may accept several proposals"}


def _lost_text(lost: dict) -> str:
    back = f"back in round {lost['round_back']}" if lost["round_back"] is not None else "never back"
    return f"{lost['name']} from round {lost['round_lost']} ({back})"


def _detected_text(detected: list[dict]) -> str:
    return ", ".join(f"{d['part']} in round {d['round']}" for d in detected) or "none"


def _max_move_text() -> str:
    return (f"{math.degrees(MAX_MOVE.joint_rad):.3g} deg a joint, {MAX_MOVE.base_translation_mm:g} mm, "
            f"{math.degrees(MAX_MOVE.base_rotation_rad):.3g} deg a turn")


def _count_text(data: dict) -> str:
    """"N moves" (normal mode), or "N iterations" in thesis mode: the thesis's count of rounds
    (docs/cli.md, Vocabulary)."""
    if data.get("compat") == "thesis":
        return f"{data['iterations']} iterations"
    return f"{data['moves']} moves"
