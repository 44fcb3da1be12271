"""The documentation stands alone and its code runs.

1. Every relative markdown link of README.md and docs/*.md resolves: the target file exists and,
   for ``file.md#anchor`` (or ``#anchor`` on the same page), the target page has a heading whose
   GitHub slug is ``anchor``. Every backticked repository path (``src/...``, ``tests/...``,
   ``benchmarks/...``, ``examples/...``, ``docs/...``) exists, and every ``path::name`` test
   reference names a function defined in that file. Every backticked dotted name of the package
   (``softloco.bodies.beam_shape``, ``softloco.ModelBuilder.from_urdf``, or relative to it with a
   module, ``dynamics.modal.section_motion``) exists. ``docs/<page>.md#anchor`` citations in the
   code (src, tests, benchmarks, examples) resolve too.
2. The validation catalogue (docs/validation.md): every row of its tables names the test that
   checks it, as ``tests/...py::test_name`` or a test file.
3. No file of the project cites the physics notes that live outside it (the private reference and
   architecture notes, or the folder next to the repository): the physics is in docs/physics.md.
4. The code of docs/tutorial.md runs: its TOML blocks whose first line is ``# file: NAME`` are
   written to NAME, then its Python blocks run, in order, in one namespace, in a temporary
   directory (they write result files). The first run compiles the Numba kernels the tutorial
   uses (one to three minutes on a loaded 2-core machine); with the kernels cached the blocks run
   in a few seconds.

The checkers are plain functions; ``test_checkers_report_*`` feed them broken pages to show that
the tests can fail.
"""

import ast
import importlib
import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
TUTORIAL = ROOT / "docs" / "tutorial.md"

FENCE = re.compile(r"^(```|~~~).*?^\1[^\n]*$", re.M | re.S)
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
BACKTICK = re.compile(r"`([^`\n]+)`")
REPO_PATH = re.compile(
    r"(?<![\w/.-])((?:src|tests|benchmarks|examples|docs)/[\w./-]*[\w/])(?:::([A-Za-z_]\w*))?")
DOC_CITATION = re.compile(r"(?<![\w/.-])docs/([\w-]+\.md)(?:#([\w-]+))?")
HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*#*\s*$", re.M)
PACKAGE = ROOT / "src" / "softloco"
DOTTED = re.compile(r"(?<![\w.])([A-Za-z_]\w*(?:\.[A-Za-z_]\w*)+)")


def strip_fences(text):
    """The markdown text without its fenced code blocks (their backticks are not markup)."""
    return FENCE.sub("", text)


def slug(heading):
    """GitHub's anchor of a heading: inline markup dropped, lower case, punctuation removed
    (letters, digits, '_', '-' and spaces kept), spaces to hyphens."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading)     # links keep their text
    text = text.replace("`", "").strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path):
    """The anchors of the headings of a markdown file (repeated headings get -1, -2, ...)."""
    seen, out = {}, set()
    for heading in HEADING.findall(strip_fences(path.read_text(encoding="utf-8"))):
        base = slug(heading)
        count = seen.get(base, 0)
        out.add(base if count == 0 else f"{base}-{count}")
        seen[base] = count + 1
    return out


def defined_names(path):
    """Names of the functions and classes defined in a Python file (at any depth)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return {node.name for node in ast.walk(tree)
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef)}


def check_anchor(target, anchor, where, root=ROOT):
    if target.suffix == ".md" and anchor and anchor not in anchors(target):
        return [f"{where}: no heading with anchor #{anchor} in {target.relative_to(root)}"]
    return []


def check_repo_path(relative, name, where, root=ROOT):
    path = root / relative
    if not path.exists():
        return [f"{where}: cited path {relative} does not exist"]
    if name is not None:
        if path.suffix != ".py" or not path.is_file():
            return [f"{where}: {relative}::{name} does not cite a Python file"]
        if name not in defined_names(path):
            return [f"{where}: {relative} defines no {name}"]
    return []


def dotted_name(text, package=PACKAGE):
    """The package's dotted name ``text`` cites, as ``softloco.a.b``, or None when ``text`` is
    not one: it starts with ``softloco.``, or with a subpackage and a module of the package
    (``dynamics.modal.section_motion``; ``model.nq``, an attribute of a variable, is not)."""
    parts = text.split(".")
    if parts[0] == "softloco":
        return text
    if len(parts) >= 3 and (package / parts[0] / f"{parts[1]}.py").is_file():
        return f"softloco.{text}"
    return None


def name_errors(name, where):
    """Errors if the dotted ``name`` (``softloco.module.attribute...``) does not resolve: its
    longest importable module prefix, then attributes."""
    parts = name.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            value = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for attribute in parts[cut:]:
            if not hasattr(value, attribute):
                return [f"{where}: {name} does not exist ({attribute!r} is not in "
                        f"{getattr(value, '__name__', value)!r})"]
            value = getattr(value, attribute)
        return []
    return [f"{where}: {name} does not exist (no such module)"]


def cited_names(text, package=PACKAGE):
    """The package's dotted names cited in the backticked spans of a markdown text."""
    names = []
    for span in BACKTICK.findall(text):
        for match in DOTTED.findall(span):
            name = dotted_name(match, package)
            if name is not None and name not in names:
                names.append(name)
    return names


def page_errors(page, root=ROOT):
    """Broken links, anchors, cited paths and test references of one markdown page."""
    text = strip_fences(page.read_text(encoding="utf-8"))
    where = page.relative_to(root)
    errors = []
    for target in LINK.findall(text):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target):          # http:, https:, mailto:
            continue
        file_part, _, anchor = target.partition("#")
        resolved = (page.parent / file_part).resolve() if file_part else page
        if not resolved.exists():
            errors.append(f"{where}: link target {target} does not exist")
            continue
        errors += check_anchor(resolved, anchor, where, root)
    for span in BACKTICK.findall(text):
        for relative, name in REPO_PATH.findall(span):
            errors += check_repo_path(relative, name or None, where, root)
    for name in cited_names(text):
        errors += name_errors(name, where)
    return errors


TEST_REFERENCE = re.compile(r"`tests/[\w/]+\.py(?:::\w+)?`")


def catalogue_errors(page, root=ROOT):
    """Rows of the tables of the validation catalogue that name no test."""
    errors = []
    for number, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1):
        row = line.strip()
        if not row.startswith("|") or re.fullmatch(r"[|\s:-]+", row) or row.startswith("| checked"):
            continue
        if not TEST_REFERENCE.search(row.rsplit("|", 2)[-2]):
            errors.append(f"{page.relative_to(root)}:{number}: the row names no test in its "
                          f"last column")
    return errors


def source_citation_errors(path, root=ROOT):
    """``docs/<page>.md#anchor`` citations in a source file that do not resolve."""
    errors = []
    for page, anchor in DOC_CITATION.findall(path.read_text(encoding="utf-8")):
        target = root / "docs" / page
        if not target.exists():
            errors.append(f"{path.relative_to(root)}: cites docs/{page}, which does not exist")
        elif anchor and anchor not in anchors(target):
            errors.append(f"{path.relative_to(root)}: no heading #{anchor} in docs/{page}")
    return errors


# spelled in pieces so that this file does not mention them itself
FORBIDDEN = ("REFERENCE" + ".md", "ARCHITECTURE" + ".md", ".." + "/shared")
TEXT_SUFFIXES = {".py", ".md", ".txt", ".toml", ".cfg", ".ini", ".json", ".yaml", ".yml", ".rst",
                 ".urdf", ".sh"}
PROJECT_PARTS = ("README.md", "docs", "src", "tests", "benchmarks", "examples")


def project_files(part, root=ROOT):
    base = root / part
    if base.is_file():
        return [base]
    return sorted(p for p in base.rglob("*")
                  if p.is_file() and p.suffix in TEXT_SUFFIXES and "__pycache__" not in p.parts)


def forbidden_mentions(files, root=ROOT):
    out = []
    for path in files:
        for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            out += [f"{path.relative_to(root)}:{number}: {word}" for word in FORBIDDEN if word in line]
    return out


def python_blocks(text):
    """The code of the ```python fenced blocks of a markdown text, in order."""
    return re.findall(r"^```python[ \t]*\n(.*?)^```[ \t]*$", text, re.M | re.S)


def file_blocks(text):
    """(name, content) of the ```toml fenced blocks whose first line is ``# file: NAME`` (the
    content is the whole block, that line included, as a reader would save it)."""
    blocks = re.findall(r"^```toml[ \t]*\n(# file: ([\w.-]+)[ \t]*\n.*?)^```[ \t]*$", text,
                        re.M | re.S)
    return [(name, content) for content, name in blocks]


# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_links_and_cited_paths_resolve(page):
    errors = page_errors(page)
    assert not errors, "\n".join(errors)


@pytest.mark.parametrize("part", ("src", "tests", "benchmarks", "examples"))
def test_code_cites_existing_doc_sections(part):
    errors = []
    for path in project_files(part):
        if path.suffix == ".py":
            errors += source_citation_errors(path)
    assert not errors, "\n".join(errors)


def test_new_pages_are_in_the_readme_index():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    for page in ("physics.md", "validation.md", "tutorial.md"):
        assert f"docs/{page}" in readme, page


@pytest.mark.parametrize("part", PROJECT_PARTS)
def test_no_file_cites_notes_outside_the_project(part):
    mentions = forbidden_mentions(project_files(part))
    assert not mentions, "cite docs/physics.md instead:\n" + "\n".join(mentions)


def test_checkers_report_broken_links_anchors_paths_and_tests(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "tests").mkdir()
    (tmp_path / "tests" / "test_x.py").write_text("def test_there():\n    pass\n")
    (tmp_path / "docs" / "other.md").write_text("# Other page\n\n## Some `code` section, here\n")
    page = tmp_path / "docs" / "page.md"
    page.write_text(
        "# Title\n\n[ok](other.md#some-code-section-here) [ok](#title) [bad](missing.md)\n"
        "[bad anchor](other.md#nowhere) `tests/test_x.py::test_there` `tests/test_x.py::test_gone`\n"
        "`src/absent.py`\n\n```python\n`src/in_a_code_block.py` is not markup\n```\n")
    errors = page_errors(page, root=tmp_path)
    assert len(errors) == 4, errors
    assert any("missing.md" in e for e in errors) and any("#nowhere" in e for e in errors)
    assert any("test_gone" in e for e in errors) and any("src/absent.py" in e for e in errors)
    source = tmp_path / "module.py"
    cited = "docs" + "/other.md"         # in pieces: this file's own citations are checked too
    source.write_text(f'"""See {cited}#some-code-section-here and {cited}#gone."""\n')
    assert len(source_citation_errors(source, root=tmp_path)) == 1


def test_validation_catalogue_names_a_test_in_every_row():
    errors = catalogue_errors(ROOT / "docs" / "validation.md")
    assert not errors, "\n".join(errors)


def test_checkers_report_missing_names_and_rows_without_a_test(tmp_path):
    cited = cited_names("`softloco.bodies.beam_shape(model, state, name)`, `model.nq`, "
                        "`dynamics.modal.section_motion`, `softloco.nowhere.f`, "
                        "`softloco.ModelBuilder.from_url`, `src/softloco/loads/drag.py`")
    assert cited == ["softloco.bodies.beam_shape", "softloco.dynamics.modal.section_motion",
                     "softloco.nowhere.f", "softloco.ModelBuilder.from_url"]
    assert [bool(name_errors(name, "page")) for name in cited] == [False, False, True, True]
    page = tmp_path / "validation.md"
    page.write_text("| checked | reference | test |\n|---|---|---|\n"
                    "| a | b | `tests/unit/test_docs.py::test_slugs_follow_github` |\n"
                    "| c | `tests/x.py` cited elsewhere | none |\n")
    errors = catalogue_errors(page, root=tmp_path)
    assert errors == ["validation.md:4: the row names no test in its last column"]


def test_checkers_report_forbidden_mentions(tmp_path):
    bad = tmp_path / "notes.md"
    bad.write_text("fine\nsee " + FORBIDDEN[0] + " section 5\n")
    assert forbidden_mentions([bad], root=tmp_path) == [f"notes.md:2: {FORBIDDEN[0]}"]


def test_slugs_follow_github():
    assert slug("A7. Couple of eq. 48") == "a7-couple-of-eq-48"
    assert slug("Joint laws (`softloco.integrate.laws`)") == "joint-laws-softlocointegratelaws"
    assert slug("1. Hovering MAV (Section 7)") == "1-hovering-mav-section-7"


def test_tutorial_code_runs(tmp_path, monkeypatch):
    blocks = python_blocks(TUTORIAL.read_text(encoding="utf-8"))
    assert len(blocks) >= 4, "the tutorial lost its code blocks"
    monkeypatch.chdir(tmp_path)
    text = TUTORIAL.read_text(encoding="utf-8")
    files = file_blocks(text)
    assert files, "the tutorial lost its model file"
    for name, content in files:
        (tmp_path / name).write_text(content, encoding="utf-8")
    namespace = {"__name__": "__tutorial__"}
    for number, code in enumerate(blocks, 1):
        exec(compile(code, f"{TUTORIAL.name}, block {number}", "exec"), namespace)  # noqa: S102
    assert os.path.exists(tmp_path / "swimmer.h5")
