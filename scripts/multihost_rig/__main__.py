"""scripts/multihost demo --out DIR [--json] [--short] | clean   (as root)

demo: build the rig (netns, switch), run every step (multihost_rig.demo), write DIR/report.json,
take everything down again, also on Ctrl-C, SIGTERM or an error. clean: remove what a rig that was
killed outright (SIGKILL) left: its namespaces and the processes in them.
Exit 0: every check held; 1: a check failed (report.json says which); 2: bad usage or the rig
could not be built (one line); 128 + N: stopped by signal N (SIGINT 130, SIGTERM 143).
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time
from pathlib import Path

from multihost_rig import netns
from multihost_rig.demo import FULL, SHORT, Rig, demo
from multihost_rig.switch import Switch


class Terminated(Exception):
    def __init__(self, signum: int):
        super().__init__(f"stopped by signal {signum} ({signal.Signals(signum).name})")
        self.exit_code = 128 + signum


def _terminated(signum, frame):
    raise Terminated(signum)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="scripts/multihost", description="momas on several network hosts (netns)")
    parser.add_argument("action", choices=["demo", "clean"])
    parser.add_argument("--out", type=Path, help="demo: the output folder (report.json, task_*.json, sweep/, logs/)")
    parser.add_argument("--json", action="store_true", help="demo: print report.json on stdout")
    parser.add_argument("--short", action="store_true", help="demo: a short form (the tests' one, about a minute)")
    args = parser.parse_args(argv)
    try:
        if args.action == "clean":
            netns.check_root()
            removed = netns.clean()
            print("removed " + ", ".join(removed) if removed else "nothing to remove")
            return 0
        if args.out is None:
            parser.error("demo needs --out DIR")
        netns.check_can_create()
        args.out.mkdir(parents=True, exist_ok=True)
    except netns.RigError as exc:
        print(exc, file=sys.stderr)
        return 2
    return run_demo(args.out.resolve(), args.short, args.json)


def run_demo(out: Path, short: bool, as_json: bool) -> int:
    signal.signal(signal.SIGTERM, _terminated)
    start = time.monotonic()
    rig, code = None, 1
    try:
        switch = Switch(netns.create_hosts())
        switch.start()
        rig = Rig(out, SHORT if short else FULL, switch)
        rig.report.update(short=short)
        code = 0 if demo(rig) else 1
    except (netns.RigError, Terminated, KeyboardInterrupt) as exc:
        print(f"multihost: {exc or type(exc).__name__}; taking the rig down", file=sys.stderr)
        if rig is not None:
            rig.report.update(ok=False, error=str(exc) or type(exc).__name__)
        code = 2 if isinstance(exc, netns.RigError) else getattr(exc, "exit_code", 128 + signal.SIGINT)
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)  # the take-down is not interrupted in its turn
        if rig is not None:
            rig.stop_all()
            rig.switch.stop()
        netns.clean()
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if rig is not None:
        rig.report["wall_s"] = round(time.monotonic() - start, 1)
        (out / "report.json").write_text(json.dumps(rig.report, indent=2) + "\n")
        print(json.dumps(rig.report) if as_json else summary(rig.report, out))
    return code


def summary(report: dict, out: Path) -> str:
    failed = [name for name, held in report.get("checks", {}).items() if not held]
    lines = [f"multihost demo: {'every check held' if report.get('ok') else 'FAILED: ' + ', '.join(failed or ['the rig'])} "
             f"({report.get('wall_s')} s); {out / 'report.json'}"]
    for name, task in report.get("tasks", {}).items():
        lines.append(f"  task {name}: {task.get('status')}, {task.get('rounds')} rounds, "
                     f"equal to direct: {task.get('equal_to_direct')}")
    for row in report.get("delay", []):
        lines.append(f"  +{row['one_way_delay_ms']} ms one way: {row.get('ms_per_round')} ms per round, "
                     f"equal to direct: {row['equal_to_direct']}")
    if "loss" in report:
        lines.append(f"  {report['loss']['loss_percent']} % loss: equal to direct: {report['loss']['equal_to_direct']}")
    if "partition" in report:
        p = report["partition"]
        lines.append(f"  {p['host']} cut off {p['cut_s']:g} s from round {p['from_round']}: completed {p['completed']}, "
                     f"{p.get('status')}, lost agents {[a['name'] if isinstance(a, dict) else a for a in p.get('lost_agents', [])]}, "
                     f"equal to direct: {p.get('equal_to_direct')}")
    if "sweep" in report:
        lines.append(f"  sweep on Dask: equal to local: {report['sweep'].get('equal_to_local')}"
                     + (f" ({report['sweep']['error']})" if "error" in report["sweep"] else ""))
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
