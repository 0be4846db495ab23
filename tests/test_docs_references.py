"""References to the docs/ folder from code and docs point at files and sections that exist.

Covers the files git knows of (tracked, plus untracked ones that are not ignored, so that a new
file counts before it is committed). The README's examples and the doctests are
tests/test_docs.py's.
"""

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
METHOD = "docs/method.md"

#: The files whose docs/ references are checked: code, docs, notebooks and configuration.
SUFFIXES = (".py", ".md", ".ipynb", ".yaml", ".yml", ".toml")
NAMES = ("Makefile",)
#: Never searched for docs/ references: run outputs (their paths are data, not citations).
EXCLUDED = (".venv/", ".git/", "results/", "runs/")

#: Folders under docs/ that the code writes (the RL study's report, ``agents/study.py``):
#: cited before a run has produced them.
GENERATED = ("docs/rl",)

#: A docs/ path, not part of a longer path or word (nor of base64 data in a notebook), with
#: placeholders such as <task> or {name} kept so that templates can be told apart.
DOCS_PATH = re.compile(r"(?<![\w./+-])docs/[\w./<>{}*-]*[\w/<>{}*]")
#: docs/method.md followed by one or more sections: "§3", "§1 and §5", "§1, §5", across lines.
SECTION_REFERENCE = re.compile(re.escape(METHOD) + r"((?:\s*(?:,|and)?\s*§\s*\d+)+)")
HEADING = re.compile(r"^## (\d+)\. \S", re.M)
#: The outside folder the method used to be cited from (spelt in two parts so that this file
#: does not mention it).
OUTSIDE = "../" + "shared"


def git_files(*options: str) -> list[str]:
    output = subprocess.run(
        ["git", "ls-files", "-z", *options],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return [name for name in output.split("\0") if name]


def repository_files(excluded: tuple[str, ...] = EXCLUDED) -> list[str]:
    """Tracked and untracked-but-not-ignored files that exist, outside ``excluded`` folders."""
    names = set(git_files()) | set(git_files("--others", "--exclude-standard"))
    return sorted(
        name for name in names if not name.startswith(excluded) and (ROOT / name).is_file()
    )


def cited_files() -> list[str]:
    return [
        name for name in repository_files() if name.endswith(SUFFIXES) or Path(name).name in NAMES
    ]


def read(name: str) -> str:
    return (ROOT / name).read_text(encoding="utf-8", errors="replace")


def citations(pattern: re.Pattern[str]) -> dict[str, list[str]]:
    """Every match of ``pattern`` (its first group if it has one), with the files citing it."""
    found: dict[str, list[str]] = {}
    for name in cited_files():
        for match in pattern.finditer(read(name)):
            key = match.group(1) if pattern.groups else match.group(0)
            found.setdefault(key, []).append(name)
    return found


def cited_paths() -> dict[str, list[str]]:
    return {path.rstrip("."): names for path, names in citations(DOCS_PATH).items()}


def cited_sections() -> dict[int, list[str]]:
    sections: dict[int, list[str]] = {}
    for run, names in citations(SECTION_REFERENCE).items():
        for number in re.findall(r"§\s*(\d+)", run):
            sections.setdefault(int(number), []).extend(names)
    return sections


def is_generated(path: str) -> bool:
    return any(path == folder or path.startswith(folder + "/") for folder in GENERATED)


def test_git_lists_this_file_and_the_method():
    files = repository_files()
    assert "tests/test_docs_references.py" in files
    assert METHOD in files


def test_the_method_is_cited():
    paths = cited_paths()
    assert METHOD in paths
    # Cited from the code, not only from the README.
    assert any(name.startswith("hqp_env/") for name in paths[METHOD])


def test_every_cited_docs_path_exists():
    missing = {}
    for path, names in cited_paths().items():
        if is_generated(path):
            continue
        template = re.search(r"[<>{}*]", path)
        # A template (a file name with <task> in it, say) needs its fixed folder.
        target = path[: path.rfind("/", 0, template.start())] if template else path
        if not (ROOT / target).exists():
            missing[path] = sorted(set(names))
    assert not missing, f"docs/ paths cited but absent: {missing}"


def test_generated_folders_are_still_cited():
    paths = cited_paths()
    for folder in GENERATED:
        assert any(path == folder or path.startswith(folder + "/") for path in paths), folder


def test_every_cited_section_of_the_method_exists():
    headings = {int(number) for number in HEADING.findall(read(METHOD))}
    sections = cited_sections()
    assert sections, f"no file cites a section of {METHOD}"
    missing = {number: sorted(set(names)) for number, names in sections.items()}
    for number in headings:
        missing.pop(number, None)
    assert not missing, f"sections cited but not headed '## N.' in {METHOD}: {missing}"


def test_the_method_numbers_its_sections_in_order():
    numbers = [int(number) for number in HEADING.findall(read(METHOD))]
    assert numbers == list(range(1, len(numbers) + 1))
    assert not re.search(r"^## (?!\d+\. )", read(METHOD), re.M), "unnumbered '## ' heading"


@pytest.mark.parametrize(
    ("text", "paths", "sections"),
    [
        ("see docs/method.md §3.", ["docs/method.md"], [3]),
        ("(docs/method.md §1 and §5)", ["docs/method.md"], [1, 5]),
        ("docs/method.md\n    §6, without", ["docs/method.md"], [6]),
        ("`docs/rl/curves_<task>.png`", ["docs/rl/curves_<task>.png"], []),
        ("hqp_env/docs/x.md and mydocs/y.md", [], []),
    ],
)
def test_the_patterns_read_references_as_written(text, paths, sections):
    assert [path.rstrip(".") for path in DOCS_PATH.findall(text)] == paths
    found = [int(n) for run in SECTION_REFERENCE.findall(text) for n in re.findall(r"\d+", run)]
    assert found == sections


def test_no_file_mentions_the_outside_folder():
    offenders = [
        name
        for name in repository_files(excluded=(".venv/", ".git/"))
        if OUTSIDE.encode() in (ROOT / name).read_bytes()
    ]
    assert not offenders, f"files citing {OUTSIDE}: {offenders}"
