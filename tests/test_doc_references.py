"""Every documentation page that the code, the scripts, the tests and the docs cite by path
(`docs/...`) exists: a page moved (as docs/geometry.md did to docs/features/) must take its
citations with it."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CITED_PAGE = re.compile(r"\bdocs/[\w./-]*\w\.(?:md|png|svg|ipynb)\b")


def tracked_text_files() -> list[Path]:
    """The repository's tracked files that can cite a page (code, scripts, tests, docs, examples);
    not this file, whose examples cite pages that need not exist."""
    listed = subprocess.run(["git", "-C", str(ROOT), "ls-files"], capture_output=True, text=True, check=True)
    suffixes = {".py", ".pyi", ".md", ".yaml", ".yml", ".toml", ".js", ".html", ".css", ""}
    return [ROOT / name for name in listed.stdout.splitlines()
            if Path(name).suffix in suffixes and (ROOT / name).is_file() and ROOT / name != Path(__file__)]


def cited_pages(text: str) -> set[str]:
    return set(CITED_PAGE.findall(text))


def test_the_pattern_finds_a_citation_in_a_message_and_a_markdown_link():
    assert cited_pages("(motion_limits in its robot file, docs/features/timed-trajectories.md)") == {
        "docs/features/timed-trajectories.md"}
    assert cited_pages("see [the page](docs/performance.md#the-round-loop) and docs/images/x.png.") == {
        "docs/performance.md", "docs/images/x.png"}


def test_every_cited_docs_path_exists():
    missing = []
    for path in tracked_text_files():
        text = path.read_text(encoding="utf-8", errors="replace")
        missing += [f"{path.relative_to(ROOT)}: {page}" for page in sorted(cited_pages(text))
                    if not (ROOT / page).exists()]
    assert not missing, "pages cited but missing:\n" + "\n".join(missing)
