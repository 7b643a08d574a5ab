"""The stress and fault campaign of issues 16 and 24 (run it with scripts/stress).

Each case runs the real `momas` command line in a subprocess (the momas of this interpreter, with
PYTHONPATH as given) as a careless or hostile user would, and checks what a user must see: one
line on stderr and the documented exit code, no traceback, nothing half-written, no temporary
file, no process left behind. Cases wait for conditions (a file's lines, a progress count), never
for a time; the timeouts only bound a broken case. The "inputs" cases (issue 24: hostile files and
values) must also answer within BOUNDED_CPU_S of CPU time and BOUNDED_RSS_MB of memory, measured by
/usr/bin/time -v (CPU time, not wall time: the machine may be shared); "web inputs" send such values
to the web API in process and want 422 naming the field, the health route answering. The table at the
end counts per category the cases tried, passed and failed, the tracebacks and hangs seen, and the
largest CPU time and memory of a refused run, then names each failure.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

MOMAS = [sys.executable, "-m", "momas"]
ROOT = Path(__file__).resolve().parents[1]
CASE_TIMEOUT_S = 300
LONG_RUN = ["--target", "2000,0,900", "--steps", "0.001,0.01,0.001", "--tolerance", "0.0001",
            "--max-rounds", "10000000"]
SMALL_SWEEP = ["--scenarios", "2", "--steps-set", "1,5", "--faults", "none", "--no-progress", "--jobs", "2"]
CYCLIC_URDF = ('<robot name="c"><link name="a"/><link name="b"/>'
               '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>'
               '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
               '<joint name="j2" type="revolute"><parent link="b"/><child link="a"/><axis xyz="0 0 1"/>'
               '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>')
MEMORY_CAP_BYTES = 2 * 1024 ** 3  # a case that would exhaust the machine stops at this instead
BOUNDED_TIMEOUT_S = 60  # an "inputs" case still running after this is a hang
BOUNDED_CPU_S = 5.0
BOUNDED_RSS_MB = 200.0
TIME = "/usr/bin/time"


class CaseFailed(AssertionError):
    pass


@dataclass
class Seen:
    """What the runs of the current case showed: tracebacks, hangs, the largest CPU s, RSS MB and wall s."""
    tracebacks: int = 0
    hangs: int = 0
    cpu_s: float = 0.0
    rss_mb: float = 0.0
    wall_s: float = 0.0


SEEN = Seen()


def check(condition: bool, why: str) -> None:
    if not condition:
        raise CaseFailed(why)


@dataclass
class Case:
    category: str
    name: str
    run: Callable[[Path], None]  # raises CaseFailed (or anything) when the case fails


def capped() -> None:
    """In a child: memory capped (a runaway case fails instead of swapping the machine)."""
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP_BYTES, MEMORY_CAP_BYTES))


def small_files() -> None:
    """In a child: files may not grow beyond 4 KiB (EFBIG, as a full disk), SIGXFSZ ignored."""
    capped()
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))


def momas(*args: str, preexec=capped, timeout_s: float = CASE_TIMEOUT_S,
          time_to: str | None = None) -> subprocess.CompletedProcess:
    """`momas ARGS` (under /usr/bin/time -v writing to `time_to` if given); its hangs and tracebacks counted."""
    timed = [TIME, "-v", "-o", time_to] if time_to else []
    with subprocess.Popen([*timed, *MOMAS, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          preexec_fn=preexec, start_new_session=True) as child:
        try:
            out, err = child.communicate(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            SEEN.hangs += 1
            os.killpg(child.pid, signal.SIGKILL)  # its own session: /usr/bin/time and momas
            child.communicate()
            raise CaseFailed(f"a hang: still running after {timeout_s:g} s") from None
    SEEN.tracebacks += "Traceback" in err
    return subprocess.CompletedProcess(child.args, child.returncode, out, err)


def measured_momas(*args: str, preexec=capped) -> subprocess.CompletedProcess:
    """`momas ARGS` under /usr/bin/time -v: checked within BOUNDED_CPU_S and BOUNDED_RSS_MB, a hang
    after BOUNDED_TIMEOUT_S."""
    if not Path(TIME).is_file():
        return momas(*args, preexec=preexec, timeout_s=BOUNDED_TIMEOUT_S)
    with tempfile.NamedTemporaryFile("r", suffix=".time") as report:
        proc = momas(*args, preexec=preexec, timeout_s=BOUNDED_TIMEOUT_S, time_to=report.name)
        values = dict(line.strip().rsplit(": ", 1) for line in report.read().splitlines() if ": " in line)
    cpu_s = float(values["User time (seconds)"]) + float(values["System time (seconds)"])
    rss_mb = int(values["Maximum resident set size (kbytes)"]) / 1024
    wall_s = sum(float(part) * 60 ** k for k, part in enumerate(reversed(
        values["Elapsed (wall clock) time (h:mm:ss or m:ss)"].split(":"))))
    SEEN.cpu_s, SEEN.rss_mb, SEEN.wall_s = max(SEEN.cpu_s, cpu_s), max(SEEN.rss_mb, rss_mb), max(SEEN.wall_s, wall_s)
    check(cpu_s < BOUNDED_CPU_S, f"{cpu_s:.1f} s of CPU (the bound: {BOUNDED_CPU_S:g} s)")
    check(rss_mb < BOUNDED_RSS_MB, f"{rss_mb:.0f} MB (the bound: {BOUNDED_RSS_MB:g} MB)")
    return proc


def one_line(proc, code: int, field: str | tuple[str, ...] | None) -> None:
    """One line on stderr, exit `code`, no traceback; the line contains `field` (each of them)."""
    lines = proc.stderr.strip().splitlines()
    check(proc.returncode == code, f"exit {proc.returncode}, wanted {code}: {proc.stderr.strip()[-300:]}")
    check("Traceback" not in proc.stderr, "a traceback: " + proc.stderr.strip()[-300:])
    check(len(lines) == 1, f"{len(lines)} lines on stderr: {proc.stderr.strip()[:300]}")
    for text in (field,) if isinstance(field, str) else field or ():
        check(text in lines[0], f"{text} not named: {lines[0][:300]}")


def no_temp_files(folder: Path) -> None:
    left = [p.name for p in folder.rglob("*.tmp")]
    check(not left, f"temporary files left: {left}")


def refused(args: list[str], field: str | tuple[str, ...], files: dict[str, bytes] | None = None, preexec=capped,
            bounded: bool = False) -> Callable:
    """A case: `momas run ARGS` exits 2 with one line naming `field` (each of them); {} in ARGS is the
    case's folder. `bounded`: within the CPU time and memory bounds (measured_momas)."""
    def run(folder: Path) -> None:
        for name, data in (files or {}).items():
            (folder / name).write_bytes(data)
        command = measured_momas if bounded else momas
        proc = command("run", *(a.replace("{}", str(folder)) for a in args), preexec=preexec)
        one_line(proc, 2, field)
        check(proc.stdout == "", "output on stdout")
        no_temp_files(folder)
    return run


def to_fifo(folder: Path) -> None:
    """A FIFO of the case's own stands for /dev/full: a writer that renamed over it breaks nothing."""
    os.mkfifo(folder / "fifo")
    refused(["--scenario", "1", "--trace", "{}/fifo"], "--trace")(folder)
    check((folder / "fifo").is_fifo(), "the FIFO was replaced")


def bad_input_cases() -> list[Case]:
    """Every task option with values it must refuse, and the cases the campaign found."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    from momas.schema import properties, value_schema

    bad_values = {"number": ["nan", "inf", "x", "", "١٢"], "integer": ["x", "1.5", "٢", ""],
                  "array-number": ["nan,0,0", "1,,2", "١٢٣,0,900", "a,b,c"], "array-integer": ["x", "٣", "1.5"],
                  "enum": ["nope"]}
    cases = []
    for name, prop in properties().items():
        option, value = prop.get("x-cli-option"), value_schema(prop)
        if option is None or value.get("type") in ("boolean", "object", "string") and "enum" not in value:
            continue
        kind = "enum" if "enum" in value else value["type"]
        if kind == "array":
            kind = "array-" + value.get("items", {}).get("type", "number")
        where = [] if option in ("--scenario", "--target") else ["--scenario", "1"]
        for text in bad_values.get(kind, []):
            cases.append(Case("bad input", f"{option} {text!r}", refused([*where, option, text, "--max-rounds", "2"]
                                                                         if option != "--max-rounds"
                                                                         else [*where, option, text], option)))
    cases += [
        Case("bad input", "--broken-joints 3,3", refused(["--scenario", "1", "--broken-joints", "3,3"], "--broken-joints")),
        Case("bad input", "--trace ''", refused(["--scenario", "1", "--trace", ""], "--trace")),
        Case("bad input", "--sniff ''", refused(["--scenario", "1", "--sniff", ""], "--sniff")),
        Case("bad input", "--sniff to a folder", refused(["--scenario", "1", "--sniff", "{}"], "--sniff")),
        Case("bad input", "--trace to a folder", refused(["--scenario", "1", "--trace", "{}"], "--trace")),
        Case("bad input", "--sniff in /proc", refused(["--scenario", "1", "--sniff", "/proc/momas.jsonl"], "--sniff")),
        Case("bad input", "--trace to a FIFO (as to a device)", to_fifo),
        Case("bad input", "--scenario-file not UTF-8",
             refused(["--scenario-file", "{}/s.yaml"], "--scenario-file", {"s.yaml": b"scenario: 1\n# \xff\n"})),
        Case("bad input", "--robot file not UTF-8",
             refused(["--scenario", "1", "--robot", "{}/r.yaml"], "--robot", {"r.yaml": b"name: \xe9\n"})),
        Case("bad input", "URDF with a cycle",
             refused(["--target", "100,0,100", "--robot", "{}/c.urdf"], "urdf", {"c.urdf": CYCLIC_URDF.encode()})),
        Case("bad input", "malformed URDF",
             refused(["--target", "100,0,100", "--robot", "{}/m.urdf"], "urdf", {"m.urdf": b'<robot name="x"><link'})),
        Case("bad input", "--scenario-file a folder", refused(["--scenario-file", "{}"], "--scenario-file")),
    ]
    return cases


def alias_bomb() -> str:
    """A YAML value of a few hundred bytes that is 9**9 numbers if its aliases are followed (the
    "billion laughs"): a list of nine lists, each of nine aliases of the one before."""
    levels = ["&a [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    levels += [f"&{name} [{', '.join([f'*{prev}'] * 9)}]" for prev, name in zip("abcdefgh", "bcdefghi")]
    return f"[{', '.join(levels)}]"


DH_ROBOT = ("name: r\nunits: {length: mm, angle: deg}\nmount_mm: [0, 0, 300]\n"
            "base: {type: differential_drive, footprint_mm: [600, 400]}\n"
            "chain:\n  - {name: j1, theta: q, d: 100, a: 0, alpha: 0, limits: [-90, 90]}\n"
            "  - {name: j2, theta: q, d: 0, a: 300, alpha: 0, limits: [-90, 90]}\n")
NINES = "9" * 5000
DEEP = "[" * 5000 + "]" * 5000
DEEP_MAP = "{a: " * 5000 + "1" + "}" * 5000


def file_case(name: str, text: str, fields: tuple[str, ...], options: tuple[str, ...] = ()) -> Case:
    """--scenario-file with `text`: exit 2, one line naming each of `fields`, within the time and memory bounds."""
    return Case("inputs", name, refused(["--scenario-file", "{}/s.yaml", *options], fields,
                                        {"s.yaml": text.encode()}, bounded=True))


def robot_case(name: str, text: str, fields: tuple[str, ...], suffix: str = "yaml") -> Case:
    return Case("inputs", name, refused(["--target", "300,0,400", "--robot", f"{{}}/r.{suffix}"], fields,
                                        {f"r.{suffix}": text.encode()}, bounded=True))


def option_case(name: str, args: list[str], fields: tuple[str, ...]) -> Case:
    return Case("inputs", name, refused(args, fields, bounded=True))


def urdf_package_robot(package: str, path: str) -> str:
    return f"name: p\nurdf: {{package: {package!r}, path: {path!r}}}\nbase: {{type: fixed}}\n"


def two_component_axis_urdf() -> str:
    return ('<robot name="a"><link name="l0"/><link name="l1"/><joint name="j1" type="revolute">'
            '<parent link="l0"/><child link="l1"/><axis xyz="0 1"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>')


def input_cases() -> list[Case]:
    """Issue 24's cases: YAML bombs and nests, huge integers, tiny periods, odd robot files, numbers
    past their physical range; each one line naming the field and its range, exit 2, < 5 s CPU, < 200 MB."""
    bomb = alias_bomb()
    cases = [file_case(f"alias bomb: {key}", text, ("aliases",)) for key, text in (
        ("seed", f"scenario: 1\nseed: {bomb}\n"), ("tolerance_mm", f"scenario: 1\ntolerance_mm: {bomb}\n"),
        ("target_mm", f"target_mm: {bomb}\n"),
        ("sphere radius", f"target_mm: [600, 0, 900]\nobstacles: [{{sphere: {{centre_mm: [0, 0, 0], radius_mm: {bomb}}}}}]\n"),
        ("trajectory centre", f"target_mm: [600, 0, 900]\ntrajectory: {{type: circle, centre: {bomb}}}\n"),
        ("trajectory radius", f"target_mm: [600, 0, 900]\ntrajectory: {{type: circle, radius: {bomb}}}\n"),
        ("box yaw", f"target_mm: [600, 0, 900]\nobstacles: [{{box: {{centre_mm: [0, 0, 0], size_mm: [1, 1, 1], "
                    f"yaw_deg: {bomb}}}}}]\n"))]
    cases += [
        robot_case("robot alias bomb: name", DH_ROBOT.replace("name: r", f"name: {bomb}"), ("aliases",)),
        robot_case("robot alias bomb: description", DH_ROBOT + f"description: {bomb}\n", ("aliases",)),
        robot_case("robot alias bomb: row name", DH_ROBOT.replace("name: j1", f"name: {bomb}"), ("aliases",)),
        robot_case("robot alias bomb: alpha", DH_ROBOT.replace("alpha: 0,", f"alpha: {bomb},", 1), ("aliases",)),
    ]
    cases += [
        file_case("duplicate key", "scenario: 1\nseed: 1\nseed: 2\n", ("duplicate key 'seed'",)),
        file_case("nested lists 5000 deep", f"scenario: 1\ntarget_mm: {DEEP}\n", ("nested deeper than 32",)),
        file_case("nested maps 5000 deep", f"scenario: 1\nbase: {DEEP_MAP}\n", ("nested deeper than 32",)),
        robot_case("robot file nested 5000 deep", DH_ROBOT + f"extra: {DEEP}\n", ("nested deeper than 32",)),
        file_case("5000-digit max_rounds", f"scenario: 1\nmax_rounds: {NINES}\n", ("at most 30",)),
        file_case("5000-digit seed", f"scenario: 1\nseed: {NINES}\n", ("at most 30",)),
        option_case("--max-rounds of 5000 digits", ["--scenario", "1", "--max-rounds", NINES],
                    ("--max-rounds", "at most 30")),
        option_case("--trajectory-params period=1e-320", ["--target", "600,0,900", "--trajectory", "sine",
                                                          "--trajectory-params", "period=1e-320"], ("period", "1..")),
        file_case("file trajectory period 1e-320", "target_mm: [600, 0, 900]\ntrajectory: {type: sine, period: 1.0e-320}\n",
                  ("trajectory: period", "1..")),
        robot_case("robot units a list", DH_ROBOT.replace("units: {length: mm, angle: deg}", "units: [mm, deg]"),
                   ("units",)),
        robot_case("robot units.length a list", DH_ROBOT.replace("length: mm", "length: [mm]"), ("units.length", "mm")),
        robot_case("robot units.angle a map", DH_ROBOT.replace("angle: deg", "angle: {a: 1}"), ("units.angle", "deg")),
        robot_case("URDF package ''", urdf_package_robot("", "x.urdf"), ("urdf.package",)),
        robot_case("URDF package os", urdf_package_robot("os", "x.urdf"), ("urdf.package", "not a package")),
        robot_case("URDF package ..", urdf_package_robot("..", "x.urdf"), ("urdf.package",)),
        robot_case("URDF package path ../..", urdf_package_robot("momas", "../../etc/passwd"), ("urdf.path", "relative")),
        robot_case("URDF package path absolute", urdf_package_robot("momas", "/etc/passwd"), ("urdf.path", "relative")),
        robot_case("URDF axis of 2 components", two_component_axis_urdf(), ("axis", "3 finite numbers"), "urdf"),
        file_case("circle near 1e300", "scenario: 1\nobstacles: [{circle: {centre_mm: [1.0e+300, 1.0e+300], "
                  "radius_mm: 1.0e+300}}]\n", ("obstacles[0].circle", "100000")),
        file_case("circle with an unknown key", "scenario: 1\nobstacles: [{circle: {centre_mm: [2000, 0], "
                  "radius_mm: 300, colour: red}}]\n", ("obstacles[0].circle.colour", "allowed")),
        file_case("every joint and the base broken", "scenario: 1\nfaults: {joints: [1, 2, 3, 4, 5, 6], base: true}\n",
                  ("faults.joints", "nothing can move")),
        file_case("sphere radius 5e-324", "scenario: 1\nobstacles: [{sphere: {centre_mm: [2000, 0, 500], "
                  "radius_mm: 5.0e-324}}]\n", ("sphere.radius_mm", "0.001..")),
        file_case("box of 1e-300 mm", "scenario: 1\nobstacles: [{box: {centre_mm: [2000, 0, 500], "
                  "size_mm: [1.0e-300, 1, 1]}}]\n", ("box.size_mm", "0.001..")),
        file_case("target NaN", "target_mm: [.nan, 0, 900]\n", ("target_mm", "finite")),
    ]
    past = {"faults.round": "faults: {joints: [3], round: 10000001}", "escapes": "escapes: 1000001",
            "seed": "seed: 18446744073709551616", "max_rounds": "max_rounds: 10000001",
            "base": "base: {x_mm: 1.0e+300}", "steps": "steps: [1, 1.0e+300, 1]",
            "orientation_weight_mm_per_deg": "orientation_weight_mm_per_deg: 1.0e+300",
            "tolerance_mm": "tolerance_mm: 1.0e+300"}
    cases += [file_case(f"{key} past its maximum", f"scenario: 1\n{line}\n", (key, "<=" if "e+" in line else ".."))
              for key, line in past.items()]
    cases += [file_case("target_mm 1e300", "target_mm: [1.0e+300, 0, 900]\n", ("target_mm", "<= 100000"))]
    cases += [file_case(f"trajectory {key} 1e300", f"target_mm: [600, 0, 900]\ntrajectory: {{type: line, {key}: {value}}}\n",
                        (f"trajectory: {key}", "100000")) for key, value in (
        ("speed", "1.0e+300"), ("radius", "1.0e+300"), ("direction", "[1.0e+300, 0, 0]"))]
    cases += [option_case(f"{option} past its maximum", ["--scenario", "1", option, value, *more], (option, bound))
              for option, value, more, bound in (
                  ("--fault-round", "10000001", ["--broken-joints", "3"], "1..10000000"), ("--escapes", "1000001", [], ".."),
                  ("--seed", "18446744073709551616", [], ".."), ("--max-rounds", "10000001", [], ".."),
                  ("--base", "1e300,0,0", [], "<= 100000"), ("--steps", "1,1e300,1", [], "<= 100000"),
                  ("--orientation-weight", "1e300", [], "<= 100000"))]
    robot_changes = (("a", ("a: 300", "a: 1.0e+300"), "chain[1].a"), ("d", ("d: 100", "d: 1.0e+300"), "chain[0].d"),
                     ("limits", ("limits: [-90, 90]", "limits: [-1.0e+300, 1.0e+300]"), "chain[0].limits"),
                     ("footprint", ("footprint_mm: [600, 400]", "footprint_mm: [1.0e+300, 400]"), "base.footprint_mm"))
    cases += [robot_case(f"robot DH {name} 1e300", DH_ROBOT.replace(*change, 1), (key, "100000" if name != "limits"
                                                                                 else "36000"))
              for name, change, key in robot_changes]
    return cases


def web_refused(body: dict, field: str) -> Callable:
    """A case: POST /api/tasks with `body` (the app in process) is a 422 naming `field` in one line,
    and the health route answers."""
    def run(folder: Path) -> None:
        from fastapi.testclient import TestClient
        from momas.web.app import create_app

        with TestClient(create_app(folder / "data"), base_url="http://127.0.0.1") as client:
            response = client.post("/api/tasks", json=body)
            check(response.status_code == 422, f"status {response.status_code}: {response.text[:300]}")
            detail = response.json()["detail"][0]
            check(detail["loc"][:2] == ["body", field], f"loc {detail['loc']}")
            check(detail["msg"].startswith(field) and "\n" not in detail["msg"], f"msg {detail['msg'][:300]}")
            check(client.get("/api/health").json() == {"status": "ok"}, "health")
            check(client.get("/api/tasks").json() == [], "a task started")
    return run


def web_input_cases() -> list[Case]:
    """Issue 24's values over the web API: 422 naming the field."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    from momas.limits import MAX_ESCAPES, MAX_ROUNDS, MAX_SEED

    target = {"target_mm": [600, 0, 900]}
    bodies = [
        ("target 1e300", {"target_mm": [1e300, 0, 900]}, "target_mm"),
        ("base 1e300", {"scenario": 1, "base": [1e300, 0, 0]}, "base"),
        ("steps 1e300", {"scenario": 1, "steps": [1, 1e300, 1]}, "steps"),
        ("orientation weight 1e300", {"scenario": 1, "orientation_weight_mm_per_deg": 1e300},
         "orientation_weight_mm_per_deg"),
        ("max_rounds past its maximum", {"scenario": 1, "max_rounds": MAX_ROUNDS + 1}, "max_rounds"),
        ("seed past its maximum", {"scenario": 1, "seed": MAX_SEED + 1}, "seed"),
        ("escapes past their maximum", {"scenario": 1, "escapes": MAX_ESCAPES + 1}, "escapes"),
        ("fault_round past its maximum", {"scenario": 1, "broken_joints": [3], "fault_round": MAX_ROUNDS + 1},
         "fault_round"),
        ("every joint and the base broken", {"scenario": 1, "broken_joints": [1, 2, 3, 4, 5, 6], "broken_base": True},
         "broken_joints"),
        ("circle with an unknown key", {"scenario": 1, "obstacles": [
            {"circle": {"centre_mm": [2000, 0], "radius_mm": 300, "colour": "red"}}]}, "obstacles"),
        ("circle near 1e300", {"scenario": 1, "obstacles": [
            {"circle": {"centre_mm": [1e300, 1e300], "radius_mm": 1e300}}]}, "obstacles"),
        ("sphere radius 5e-324", {"scenario": 1, "obstacles": [
            {"sphere": {"centre_mm": [2000, 0, 500], "radius_mm": 5e-324}}]}, "obstacles"),
        ("trajectory period 1e-320", {**target, "trajectory": "sine", "trajectory_params": {"period": 1e-320}},
         "trajectory_params"),
        ("trajectory speed 1e300", {**target, "trajectory": "line", "trajectory_params": {"speed": 1e300}},
         "trajectory_params"),
    ]
    return [Case("web inputs", name, web_refused(body, field)) for name, body, field in bodies]


def limit_cases() -> list[Case]:
    return [
        Case("limits", "synthetic:513 joints", refused(["--scenario", "1", "--robot", "synthetic:513"], "--robot")),
        Case("limits", "--scenario-file /dev/zero", refused(["--scenario-file", "/dev/zero"], "--scenario-file")),
    ]


def full_disk_cases() -> list[Case]:
    cases = [Case("full disk", f"{option} past the file-size limit",
                  refused(["--scenario", "1", option, "{}/out"], option, preexec=small_files))
             for option in ("--trace", "--sniff")]
    if os.geteuid() == 0:
        cases += [Case("full disk", f"{option} on a full tmpfs", on_tmpfs(option)) for option in ("--trace", "--sniff")]
    return cases


def on_tmpfs(option: str) -> Callable:
    def run(folder: Path) -> None:
        mount = folder / "full"
        mount.mkdir()
        subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16k", "tmpfs", str(mount)], check=True)
        try:
            refused(["--scenario", "1", option, f"{mount}/out"], option)(mount)
            check(list(mount.iterdir()) == [], "files left on the full disk")
        finally:
            subprocess.run(["umount", str(mount)], check=True)
    return run


def file_mode_cases() -> list[Case]:
    def trace_mode(folder: Path) -> None:
        proc = momas("run", "--scenario", "1", "--max-rounds", "2", "--trace", str(folder / "t.tsv"))
        check(proc.returncode == 0, proc.stderr)
        mask = os.umask(0)
        os.umask(mask)
        mode = (folder / "t.tsv").stat().st_mode & 0o777
        check(mode == 0o666 & ~mask, f"trace mode {mode:o}, wanted {0o666 & ~mask:o}")

    def secret_mode(folder: Path) -> None:
        sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
        from momas.runtime.spade.deployment import Deployment

        path = folder / "deployment.json"
        Deployment("localhost", "127.0.0.1", 5222, {"supervisor": "secret"}).save(path)
        mode = path.stat().st_mode & 0o777
        check(mode == 0o600, f"credentials mode {mode:o}, wanted 600")

    return [Case("file modes", "trace file: 0666 less the umask", trace_mode),
            Case("file modes", "credentials file: 0600", secret_mode)]


def wait_for(condition: Callable[[], bool], proc: subprocess.Popen, what: str) -> None:
    deadline = time.monotonic() + CASE_TIMEOUT_S
    while not condition():
        check(proc.poll() is None, f"ended before {what}")
        check(time.monotonic() < deadline, f"no {what}")
        time.sleep(0.05)


def sniff_lines(folder: Path) -> int:
    temps = list(folder.glob(".s.jsonl.*.tmp"))
    return temps[0].read_bytes().count(b"\n") if temps else 0


def signalled_run(signum: int) -> Callable:
    def run(folder: Path) -> None:
        trace, sniff = folder / "t.tsv", folder / "s.jsonl"
        proc = subprocess.Popen([*MOMAS, "run", *LONG_RUN, "--json", "--trace", str(trace), "--sniff", str(sniff)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=capped)
        wait_for(lambda: sniff_lines(folder) >= 50, proc, "sniff lines")
        proc.send_signal(signum)
        out, err = proc.communicate(timeout=CASE_TIMEOUT_S)
        one_line(subprocess.CompletedProcess(proc.args, proc.returncode, out, err), 128 + signum, "interrupted")
        data = json.loads(out)
        check(data["status"] == "interrupted", f"status {data['status']}")
        check(len(trace.read_text().splitlines()) == data["moves"] + 2, "trace rows != moves + 1")
        check(json.loads(sniff.read_text().splitlines()[-1])["content"] == {"status": "interrupted"}, "sniff end")
        no_temp_files(folder)
    return run


def killed_run(folder: Path) -> None:
    sniff = folder / "s.jsonl"
    proc = subprocess.Popen([*MOMAS, "run", *LONG_RUN, "--sniff", str(sniff)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, preexec_fn=capped)
    wait_for(lambda: sniff_lines(folder) >= 50, proc, "sniff lines")
    proc.kill()
    proc.wait(timeout=60)
    check(momas("run", "--scenario", "1", "--max-rounds", "2", "--sniff", str(sniff)).returncode == 0, "rerun")
    no_temp_files(folder)


def closed_stdout(folder: Path) -> None:
    proc = subprocess.Popen([*MOMAS, "run", "--scenario", "1", "--max-rounds", "5"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, preexec_fn=capped)
    proc.stdout.close()
    check(proc.wait(timeout=CASE_TIMEOUT_S) == 141, f"exit {proc.returncode}")
    check(proc.stderr.read() == b"", "stderr not empty")


def children(pid: int) -> list[int]:
    found = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True)
    return [int(line) for line in found.stdout.split()]


def alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def signalled_sweep(signum: int) -> Callable:
    def run(folder: Path) -> None:
        out = folder / "sweep"
        proc = subprocess.Popen([*MOMAS, "sweep", "--out", str(out), *SMALL_SWEEP], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, preexec_fn=capped)
        progress = out / "progress.json"
        wait_for(lambda: progress.is_file() and json.loads(progress.read_text())["done"] >= 1, proc, "a finished run")
        workers = children(proc.pid)
        proc.send_signal(signum)
        _, err = proc.communicate(timeout=CASE_TIMEOUT_S)
        deadline = time.monotonic() + 60
        while any(alive(p) for p in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        check(not any(alive(p) for p in workers), "workers outlived the sweep")
        if signum != signal.SIGKILL:
            one_line(subprocess.CompletedProcess(proc.args, proc.returncode, "", err), 1, "re-run to resume")
            check(json.loads(progress.read_text())["state"] == "interrupted", "progress.json not interrupted")
        (out / ".results.csv.abcd1234.tmp").write_text("half")
        again = momas("sweep", "--out", str(out), *SMALL_SWEEP)
        check(again.returncode == 0, again.stderr[-300:])
        no_temp_files(out)
    return run


def signal_cases() -> list[Case]:
    return [
        Case("signals", "run: SIGINT", signalled_run(signal.SIGINT)),
        Case("signals", "run: SIGTERM", signalled_run(signal.SIGTERM)),
        Case("signals", "run: SIGKILL, then the next run", killed_run),
        Case("signals", "run: stdout closed by its reader", closed_stdout),
        Case("signals", "sweep: SIGINT", signalled_sweep(signal.SIGINT)),
        Case("signals", "sweep: SIGTERM", signalled_sweep(signal.SIGTERM)),
        Case("signals", "sweep: SIGKILL, then a resume", signalled_sweep(signal.SIGKILL)),
    ]


def pytest_case(category: str, name: str, node: str) -> Case:
    """A case that is a test of the suite (tests/NODE): it passes when pytest passes it."""
    def run(_folder: Path) -> None:
        proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"tests/{node}"],
                              capture_output=True, text=True, timeout=3 * CASE_TIMEOUT_S, cwd=ROOT)
        check(proc.returncode == 0, proc.stdout.strip()[-400:])
    return Case(category, name, run)


def reliability_cases() -> list[Case]:
    """The second campaign (issue 25): secrets in /proc, the web server's memory, orphaned servers."""
    cmdline = "test_secrets_cmdline.py::test_no_password_is_readable_in_proc_during_the_server_commands_and_a_spade_run"
    orphans = "test_orphans.py::test_a_killed_"
    return [
        pytest_case("secrets", "no password in /proc: Prosody", f"{cmdline}[prosody]"),
        pytest_case("secrets", "no password in /proc: ejabberd", f"{cmdline}[ejabberd]"),
        pytest_case("orphans", "SIGKILL of a spade run", f"{orphans}spade_run_leaves_no_server_and_no_keys"),
        pytest_case("orphans", "SIGKILL of a spade sweep --jobs 2",
                    f"{orphans}spade_sweep_of_two_workers_leaves_no_server_and_no_keys"),
        pytest_case("orphans", "SIGKILL of momas serve after a spade task",
                    f"{orphans}server_of_the_web_app_after_a_spade_task_leaves_no_xmpp_server_and_no_keys"),
        pytest_case("xmpp-server", "stop with a stale pid file", "test_xmpp_server_script.py::test_stop_with_a_stale_pid_file_leaves_the_process_of_that_pid_alone"),
        pytest_case("xmpp-server", "a restart keeps the passwords, the agents log in again",
                    "test_xmpp_server_script.py::test_a_restart_through_the_script_keeps_the_passwords_and_the_agents_log_in_again"),
        pytest_case("xmpp-server", "no stray supervisor session from a stopped agent (momas agents' check)",
                    "test_distributed_agents.py::test_a_stopped_agent_does_not_log_in_again_later"),
        pytest_case("web", "rounds over the limit: 422", "test_web_memory.py::test_a_web_task_over_the_rounds_limit_is_refused_naming_the_field"),
        pytest_case("web", "a web sweep's runs: the web rounds cap (20,000), over it 422",
                    "test_web_sweep_options.py::test_a_web_sweeps_runs_have_a_web_tasks_rounds_cap"),
        pytest_case("web", "RSS bound: 500 ended and 20 tasks at the limits",
                    "test_web_memory.py::test_the_server_rss_stays_under_the_bound_with_500_ended_and_20_tasks_at_the_limits"),
        pytest_case("web", "long integers, deep bodies of any Content-Type case, deep /api/live messages",
                    "test_web_hostile_bodies.py"),
        pytest_case("web", "a task running at SIGTERM / SIGKILL: interrupted", "test_web_interrupted.py"),
        pytest_case("non-finite", "no NaN or infinity in the JSON; synthetic:N ASCII digits", "test_non_finite.py"),
        pytest_case("signals", "run: SIGHUP, SIGQUIT, SIGUSR1 leave no *.tmp",
                    "test_interrupts.py::test_a_signal_ends_a_run_between_rounds_and_writes_what_it_did"),
        pytest_case("signals", "SIGINT during the start-up imports: one line, exit 130", "test_start_up_signal.py"),
        pytest_case("signals", "report: SIGINT at each stage, and one a finalizer swallowed: one line, exit 130",
                    "test_report_interrupt.py"),
    ]


CATEGORIES = {"bad input": bad_input_cases, "inputs": input_cases, "web inputs": web_input_cases,
              "limits": limit_cases, "full disk": full_disk_cases,
              "file modes": file_mode_cases, "signals": signal_cases, "reliability": reliability_cases}


def table(counts: dict[str, list[int]], seen: dict[str, Seen]) -> str:
    """The campaign's table: per category the cases tried, passed, failed, the tracebacks and hangs
    seen, the largest CPU time (s), memory (MB) and wall time (s: it depends on the machine's load) of
    a measured run ("-": none measured)."""
    def row(name: str, tried: int, passed: int, found: Seen) -> str:
        measured = ((f"{found.cpu_s:.1f}", f"{found.rss_mb:.0f}", f"{found.wall_s:.1f}") if found.rss_mb
                    else ("-", "-", "-"))
        return (f"{name:<12} {tried:>6} {passed:>7} {tried - passed:>7} {found.tracebacks:>11} {found.hangs:>6} "
                f"{measured[0]:>10} {measured[1]:>11} {measured[2]:>11}")

    lines = [f"{'category':<12} {'tried':>6} {'passed':>7} {'failed':>7} {'tracebacks':>11} {'hangs':>6} "
             f"{'max CPU s':>10} {'max RSS MB':>11} {'max wall s':>11}"]
    lines += [row(category, tried, passed, seen[category]) for category, (tried, passed) in counts.items()]
    everything = Seen(sum(s.tracebacks for s in seen.values()), sum(s.hangs for s in seen.values()),
                      max(s.cpu_s for s in seen.values()), max(s.rss_mb for s in seen.values()),
                      max(s.wall_s for s in seen.values()))
    lines.append(row("total", sum(c[0] for c in counts.values()), sum(c[1] for c in counts.values()), everything))
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(prog="scripts/stress", description=__doc__.splitlines()[0])
    parser.add_argument("--only", help=f"comma-separated categories among: {', '.join(CATEGORIES)}")
    parser.add_argument("--list", action="store_true", help="list the cases, run none")
    args = parser.parse_args()
    chosen = args.only.split(",") if args.only else list(CATEGORIES)
    unknown = [c for c in chosen if c not in CATEGORIES]
    if unknown:
        parser.error(f"--only: unknown category {unknown[0]!r} (among: {', '.join(CATEGORIES)})")
    cases = [case for category in chosen for case in CATEGORIES[category]()]
    if args.list:
        print("\n".join(f"{case.category}: {case.name}" for case in cases))
        return 0
    global SEEN
    failures: list[tuple[Case, str]] = []
    counts = {category: [0, 0] for category in chosen}
    seen = {category: Seen() for category in chosen}
    for number, case in enumerate(cases, 1):
        print(f"\r[{number}/{len(cases)}] {case.category}: {case.name}"[:100].ljust(100), end="", file=sys.stderr,
              flush=True)
        counts[case.category][0] += 1
        SEEN = Seen()
        with tempfile.TemporaryDirectory(prefix="momas-stress-") as folder:
            try:
                case.run(Path(folder))
                counts[case.category][1] += 1
            except Exception as exc:  # any failure of a case is reported, and the campaign goes on
                failures.append((case, f"{type(exc).__name__}: {exc}" if not isinstance(exc, CaseFailed) else str(exc)))
        total = seen[case.category]
        total.tracebacks += SEEN.tracebacks
        total.hangs += SEEN.hangs
        total.cpu_s, total.rss_mb = max(total.cpu_s, SEEN.cpu_s), max(total.rss_mb, SEEN.rss_mb)
        total.wall_s = max(total.wall_s, SEEN.wall_s)
    print(file=sys.stderr)
    print(table(counts, seen))
    for case, why in failures:
        print(f"FAILED {case.category}: {case.name}: {why}")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
