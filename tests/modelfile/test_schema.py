"""The schema is the format: every shipped model file and the reference page's example read
under it, the reference page documents every table, key and family of it, and the beam
table's keys are the parameters of Beam."""

import re
from pathlib import Path

import pytest

from softloco.bodies.beam import Beam
from softloco.io.modelfile import load_model_file, loads_model_file
from softloco.io.schema import FAMILIES, TABLES, TYPES, beam_keys, parameters
from softloco.scenarios.files import shipped_files

PAGE = Path(__file__).resolve().parents[2] / "docs" / "model-files.md"
TITLES = {"": "The top level", "model": "[model]", "bodies.<name>": "[bodies.NAME]",
          "beams.<name>": "[beams.NAME]", "frames.<name>": "[frames.NAME]",
          "placement": "Placements", "initial_state": "[initial_state]",
          "simulation": "[simulation]", "outputs": "[outputs]"}


def section(title):
    """The text of the page's '### title' section."""
    text = PAGE.read_text()
    start = text.index(f"### {title}\n")
    end = text.find("\n#", start + 1)
    return text[start:end if end > 0 else None]


@pytest.mark.parametrize("name", sorted(shipped_files()))
def test_every_shipped_file_reads_under_the_schema(name):
    spec = load_model_file(shipped_files()[name])
    assert spec.model.nb > 1 and spec.duration > 0 and spec.loads


@pytest.mark.parametrize("page", [PAGE, PAGE.parents[1] / "README.md"], ids=lambda p: p.name)
def test_the_pages_examples_read_under_the_schema(page):
    blocks = re.findall(r"```toml\n(.*?)```", page.read_text(), re.S)
    assert blocks
    for block in blocks:
        assert loads_model_file(block, page.name).model.nb > 1


@pytest.mark.parametrize("table", sorted(TABLES))
def test_the_page_documents_every_key_of_every_table(table):
    assert set(TITLES) == set(TABLES)
    text = section(TITLES[table])
    rows = dict(re.findall(r"^\| `(\w+)` \|(.*)$", text, re.M))
    assert set(rows) == set(TABLES[table]), table
    for name, key in TABLES[table].items():
        assert set(key.types) <= set(TYPES) and key.doc
        assert key.doc[1:].replace("<name>", "NAME") in rows[name], name   # the schema's words


def test_the_page_names_every_class_of_every_family():
    text = PAGE.read_text().split("## Families")[1]
    for members in FAMILIES.values():
        for member in members:
            assert f"`{member.__name__}`" in text, member.__name__


def test_every_type_has_its_check():
    from softloco.io.modelfile import _CHECKS

    assert set(_CHECKS) == set(TYPES)


def test_the_beam_table_is_beam_plus_where_and_how():
    assert beam_keys() == set(parameters(Beam))
    assert set(TABLES["beams.<name>"]) == beam_keys() | {"parent", "placement", "discretization"}


def test_a_law_added_to_the_laws_module_comes_in_without_a_change(monkeypatch):
    from dataclasses import dataclass

    from softloco.integrate import laws

    @dataclass(frozen=True, eq=False)
    class Swing(laws.Harmonic):
        """A harmonic law under another name, as a new law would come."""

    monkeypatch.setattr(laws, "Swing", Swing, raising=False)
    text = TEXT_WITH_LAW.replace("Harmonic", "Swing")
    law = loads_model_file(text).motions["arm"]
    assert type(law) is Swing and law.amplitude == 0.1


TEXT_WITH_LAW = """
[bodies.torso]
mass = 1.0
inertia = [0.01, 0.01, 0.01]

[bodies.arm]
parent = "torso"
joint = { kind = "RevoluteJoint" }
mass = 0.2
inertia = [1e-4, 1e-3, 1e-3]

[motions]
arm = { kind = "Harmonic", amplitude = 0.1, frequency = 1.0 }

[simulation]
duration = 0.1
"""
