"""Every shell example of the docs (and of README.md) marked runnable is run, and its printed
output checked; so is every Python session (a pycon block, run as a doctest).

A runnable example in docs/**/*.md or README.md is an HTML comment, then a console block:

    <!-- runnable -->              (or <!-- runnable slow -->, <!-- runnable exit=3 -->)
    ```console
    $ momas run --scenario 1       a command (`momas` runs this tree's package)
    scenario 1: stalled ...        the lines it prints (stdout and stderr)
    ...                            a line of its own: any number of lines
    ```

or a ```pycon block (`>>> ` lines and their output, as in a doctest). Inside a line of a console
block, `...` stands for any text. Words after `runnable` are pytest markers (`slow`,
`spade`, `xmpp`, `web`) or `exit=N`, the exit code of every command of the block (default 0). The
commands run in a fresh folder in which `src` and `tests` are the repository's; `momas` (or
`.venv/bin/momas`) is this tree's package run by this Python.
"""

from __future__ import annotations

import doctest
import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from conftest import ROOT

# Subprocesses of momas, each a second or two: in `make test`, not in `make test-fast`.
pytestmark = pytest.mark.slow

DOCS = ROOT / "docs"
MARKER = re.compile(r"^<!-- runnable((?: [\w=]+)*) -->$")
ELISION = "..."
MARKS = ("slow", "spade", "xmpp", "web")
COMMAND_TIMEOUT_S = 600  # a guard against a hung command, not a timing assertion


@dataclass(frozen=True)
class Example:
    """One runnable console block: where it is, its commands with their expected output lines."""
    where: str
    commands: tuple[tuple[str, tuple[str, ...]], ...]  # console: (command, expected lines)
    marks: tuple[str, ...]
    exit_code: int
    python: str | None = None  # pycon: the session's text


def parse_examples(path: Path) -> list[Example]:
    """The runnable console blocks of one Markdown file; a marker not followed by one is an error."""
    lines = path.read_text().splitlines()
    examples = []
    for number, line in enumerate(lines):
        found = MARKER.match(line.strip())
        if not found:
            continue
        where = f"{path.relative_to(ROOT) if path.is_relative_to(ROOT) else path.name}:{number + 1}"
        fence = lines[number + 1].strip() if number + 1 < len(lines) else ""
        if fence not in ("```console", "```pycon"):
            raise AssertionError(f"{where}: a runnable marker must be followed by a ```console or ```pycon block")
        words = found.group(1).split()
        marks = tuple(word for word in words if word in MARKS)
        exits = [int(word.removeprefix("exit=")) for word in words if word.startswith("exit=")]
        unknown = [word for word in words if word not in MARKS and not word.startswith("exit=")]
        if unknown:
            raise AssertionError(f"{where}: unknown words in the runnable marker: {unknown}")
        body = []
        for inner in lines[number + 2:]:
            if inner.strip() == "```":
                break
            body.append(inner)
        else:
            raise AssertionError(f"{where}: the console block is not closed")
        if fence == "```pycon":
            examples.append(Example(where, (), marks, 0, python="\n".join(body) + "\n"))
        else:
            examples.append(Example(where, _commands(body, where), marks, exits[0] if exits else 0))
    return examples


def _commands(body: list[str], where: str) -> tuple[tuple[str, tuple[str, ...]], ...]:
    if not body or not body[0].startswith("$ "):
        raise AssertionError(f"{where}: a runnable block starts with a command line ('$ ...')")
    commands: list[tuple[str, list[str]]] = []
    for line in body:
        if line.startswith("$ "):
            commands.append((line[2:], []))
        else:
            commands[-1][1].append(line)
    return tuple((command, tuple(expected)) for command, expected in commands)


def output_matches(expected: tuple[str, ...] | list[str], actual: list[str]) -> bool:
    """Whether the printed lines match the expected ones: `...` alone on a line matches any number
    of lines, `...` inside a line any text; trailing spaces are ignored."""
    patterns = [None if line.strip() == ELISION else _line_pattern(line) for line in expected]
    actual = [line.rstrip() for line in actual]
    # matched[i][j]: patterns[i:] match actual[j:]
    matched = [[False] * (len(actual) + 1) for _ in range(len(patterns) + 1)]
    matched[len(patterns)][len(actual)] = True
    for i in range(len(patterns) - 1, -1, -1):
        for j in range(len(actual), -1, -1):
            if patterns[i] is None:
                matched[i][j] = matched[i + 1][j] or (j < len(actual) and matched[i][j + 1])
            else:
                matched[i][j] = j < len(actual) and bool(patterns[i].fullmatch(actual[j])) and matched[i + 1][j + 1]
    return matched[0][0]


def _line_pattern(line: str) -> re.Pattern:
    return re.compile(".*".join(re.escape(part) for part in line.rstrip().split(ELISION)))


def all_examples() -> list[Example]:
    pages = [ROOT / "README.md", *sorted(DOCS.rglob("*.md"))]
    return [example for path in pages for example in parse_examples(path)]


def _param(example: Example):
    return pytest.param(example, id=example.where, marks=[getattr(pytest.mark, mark) for mark in example.marks])


def run_command(command: str, folder: Path) -> subprocess.CompletedProcess:
    """Run one documented command line: `momas` is this tree's package, run by this Python."""
    argv = shlex.split(command)
    if argv[0] in ("momas", ".venv/bin/momas"):
        argv = [sys.executable, "-m", "momas", *argv[1:]]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT / "src"), os.environ.get("PYTHONPATH")])),
           "COLUMNS": "200"}
    return subprocess.run(argv, cwd=folder, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          timeout=COMMAND_TIMEOUT_S)


@pytest.mark.parametrize("example", [_param(example) for example in all_examples()])
def test_a_runnable_example_of_the_docs_prints_what_the_docs_show(example, tmp_path, monkeypatch):
    if example.python is not None:
        monkeypatch.chdir(tmp_path)
        test = doctest.DocTestParser().get_doctest(example.python, {}, example.where, example.where, 0)
        runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
        runner.run(test)
        assert runner.summarize(verbose=False).failed == 0, f"{example.where}: the Python session differs (above)"
        return
    for name in ("src", "tests"):
        (tmp_path / name).symlink_to(ROOT / name)
    for command, expected in example.commands:
        done = run_command(command, tmp_path)
        assert done.returncode == example.exit_code, f"{example.where}: `{command}` exited {done.returncode}:\n{done.stdout}"
        assert output_matches(expected, done.stdout.splitlines()), (
            f"{example.where}: `{command}` printed\n{done.stdout}\nwhere the docs show\n" + "\n".join(expected))


def test_the_docs_have_runnable_examples_of_the_main_commands():
    commands = {shlex.split(command)[:2][-1] for example in all_examples() for command, _ in example.commands}
    assert {"run", "schema", "robots", "sniff"} <= commands
    assert any(example.python and example.where.startswith("README.md") for example in all_examples())


def test_the_matcher_elides_lines_and_text_and_nothing_else():
    printed = ["scenario 1: stalled after 199 iterations", "  error 1.1 mm", "  faults     none"]
    assert output_matches(["scenario 1: stalled after 199 iterations", "...", "  faults     none"], printed)
    assert output_matches(["scenario 1: stalled after ... iterations", "..."], printed)
    assert output_matches(["...", "  faults     none"], printed)
    assert output_matches(printed + ["..."], printed)  # `...` may match no line
    assert not output_matches(["scenario 1: reached after 199 iterations", "..."], printed)
    assert not output_matches(["scenario 1: stalled after 199 iterations"], printed)  # lines left over
    assert not output_matches(printed + ["  reach ..."], printed)  # a line missing
    assert not output_matches(["scenario 1: stalled after 1.9 iterations", "..."], printed)  # '.' is literal


def test_a_marker_without_a_console_block_is_an_error(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("<!-- runnable -->\n```sh\nmomas run --scenario 1\n```\n")
    with pytest.raises(AssertionError, match="followed by a ```console or ```pycon block"):
        parse_examples(page)
