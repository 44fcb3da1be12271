"""Study files refused before any case runs, with the file, the table and the key named; the
designs' cases; the tables written into a marked region of a document."""

import math

import numpy as np
import pytest

from softloco.study import StudyError, load_study, update_document
from softloco.study.designs import cases
from softloco.study.records import Store
from softloco.study.tables import markers
from tests.study.conftest import GRID, write_study

BASE = GRID.format(duration=0.1)


@pytest.mark.parametrize("change, where, detail", [
    (('path = "bodies.arm.mass"', 'path = "bodies.arm.mas"'), "[parameters.mass] path",
     "did you mean 'mass'"),
    (('path = "bodies.arm.mass"', 'path = "bodys.arm.mass"'), "[parameters.mass] path",
     "did you mean 'bodies'"),
    (('path = "bodies.arm.mass"', 'path = "bodies.arm.mass[2]"'), "[parameters.mass] path",
     "no item [2]"),
    (('path = "bodies.arm.mass"', 'path = "bodies..arm"'), "[parameters.mass] path",
     "is not a path"),
    (("values = [0.1, 0.2]\n", "values = []\n"), "[parameters.mass] values", "is empty"),
    (('kind = "grid"', 'kind = "latin"'), "[design] kind", "unknown design"),
    (("values = [0.1, 0.2]\n", "low = 0.2\nhigh = 0.1\ncount = 3\n"), "[parameters.mass] high",
     "empty range"),
    (('collect = [', 'colect = ['), "[metrics] colect", "did you mean 'collect'"),
])
def test_a_bad_study_file_is_refused_naming_file_table_and_key(tmp_path, change, where, detail):
    path = write_study(tmp_path, BASE.replace(*change))
    with pytest.raises(StudyError) as error:
        load_study(path)
    message = str(error.value)
    assert message.startswith(f"{path}: {where}") and detail in message, message


def test_an_unknown_scenario_option_is_refused(tmp_path):
    text = ('[target]\nscenario = "mav-hovering"\n[parameters.G]\n'
            'path = "parameters.shear_modulu"\nvalues = [1e6]\n[design]\nkind = "grid"\n')
    path = write_study(tmp_path, text)
    with pytest.raises(StudyError, match=r"\[parameters.G\] path = 'parameters.shear_modulu'.*"
                                         r"did you mean 'parameters.shear_modulus'"):
        load_study(path)


def test_a_value_the_model_refuses_is_reported_before_any_case(tmp_path):
    """An unknown last key passes the path check, then the model file's own checks refuse it
    when the first value is built: no output folder is made."""
    from softloco.study import run_study

    path = write_study(tmp_path, BASE.replace('path = "bodies.arm.mass"',
                                              'path = "bodies.arm.weight"'))
    with pytest.raises(StudyError, match=r"\[parameters.mass\] path = 'bodies.arm.weight': "
                                         r"the target refuses.*unknown key of \[bodies.arm\]"):
        run_study(path, out=tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_the_command_line_refuses_a_bad_file_with_code_2(tmp_path, capsys):
    from softloco.cli import main

    path = write_study(tmp_path, BASE.replace('kind = "grid"', 'kind = "sobel"'))
    assert main(["study", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "[design] kind = 'sobel': unknown design" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


SAMPLED = BASE.replace("values = [0.1, 0.2, 0.3, 0.4]", "low = 0.1\nhigh = 0.4").replace(
    "values = [0.1, 0.2]", 'low = 0.01\nhigh = 1.0\nscale = "log"').replace(
    'kind = "grid"', 'kind = "{kind}"\nsamples = 16\nseed = 3')


@pytest.mark.parametrize("kind", ["random", "lhs", "sobol"])
def test_sampled_designs_stay_in_their_ranges(tmp_path, kind):
    study = load_study(write_study(tmp_path, SAMPLED.replace("{kind}", kind)))
    drawn = cases(study)
    angles = np.array([c.values["angle"] for c in drawn])
    masses = np.array([c.values["mass"] for c in drawn])
    assert len(drawn) == 16 and np.all((angles >= 0.1) & (angles <= 0.4))
    assert np.all((masses >= 0.01) & (masses <= 1.0))
    if kind != "random":        # stratified: one sample in each sixteenth of log(mass)
        strata = np.floor((np.log(masses) - math.log(0.01)) / (math.log(100) / 16))
        assert sorted(strata) == list(range(16))
    assert [c.values for c in cases(study)] == [c.values for c in drawn]   # seeded


def test_a_sobol_design_needs_a_power_of_two(tmp_path):
    path = write_study(tmp_path, SAMPLED.replace("{kind}", "sobol").replace("samples = 16",
                                                                            "samples = 12"))
    with pytest.raises(StudyError, match=r"\[design\] samples = 12: .*power of 2"):
        load_study(path)


def test_a_grid_is_the_full_product_in_file_order(tmp_path):
    study = load_study(write_study(tmp_path, BASE))
    assert [tuple(c.values.values()) for c in cases(study)] == [
        (a, m) for a in (0.1, 0.2, 0.3, 0.4) for m in (0.1, 0.2)]


def test_a_folder_of_another_study_is_refused(tmp_path):
    Store(load_study(write_study(tmp_path, BASE)), tmp_path / "out")
    other = load_study(write_study(tmp_path, BASE.replace("0.4]", "0.5]"), "other.toml"))
    with pytest.raises(StudyError, match="holds the cases of another study"):
        Store(other, tmp_path / "out")


TABLE = BASE + '''
[[table.columns]]
value = "label"
header = "case"

[[table.columns]]
value = "max_kinetic_energy_J"
header = "max E (mJ)"
format = ".3f"
scale = 1e3
'''


def test_the_table_replaces_only_its_marked_region(tmp_path):
    study = load_study(write_study(tmp_path, TABLE))
    summary = tmp_path / "summary.csv"
    summary.write_text("id,label,status,max_kinetic_energy_J,error\n"
                       "case-0000,first,done,0.0123456,\ncase-0001,second,failed,,"
                       "DivergenceError: diverged at t = 0.2 s\n")
    begin, end = markers("pendulum")
    document = tmp_path / "doc.md"
    document.write_text(f"# Title\n\ntext before\n{begin}\nold table\n{end}\ntext after\n")
    update_document(study, summary, document)
    assert document.read_text() == (
        f"# Title\n\ntext before\n{begin}\n| case | max E (mJ) |\n|---|---|\n"
        "| first | 12.346 |\n| second | failed (DivergenceError: diverged at t = 0.2 s) |\n"
        f"{end}\ntext after\n")
    document.write_text("no markers\n")
    with pytest.raises(StudyError, match="needs one"):
        update_document(study, summary, document)


def test_an_unknown_metric_is_refused_before_any_case(tmp_path):
    from softloco.study import run_study

    path = write_study(tmp_path, BASE.replace('"steps"]', '"stepz"]'))
    with pytest.raises(StudyError, match=r"\[metrics\] collect = 'stepz': not a metric"):
        run_study(path, out=tmp_path / "out", progress=False)
    assert not list((tmp_path / "out" / "cases").iterdir())


def test_the_shipped_studies_load_and_their_tables_have_markers():
    from pathlib import Path

    from softloco.study.cli import shipped_studies

    files = shipped_studies()
    studies = {name: load_study(Path(str(path))) for name, path in files.items()}
    counts = {name: len(cases(study)) for name, study in studies.items()
              if study.design != "optimize"}
    assert counts == {"mav-calibration": 9, "mav-g-scan": 5, "dead-fish-sensitivity": 16}
    assert studies["mav-twist-calibration"].design == "optimize"
    files = {name: path for name, path in files.items() if studies[name].table["columns"]}
    document = (Path(__file__).parents[2] / "docs" / "reproduction.md").read_text()
    for name in files:
        begin, end = markers(name)
        assert document.count(begin) == 1 and document.index(begin) < document.index(end)


def test_an_unreachable_scheduler_is_an_error_naming_it(tmp_path):
    from softloco.study.engine import Cluster

    with pytest.raises(StudyError, match=r"scheduler = 'tcp://127.0.0.1:9': cannot connect"):
        Cluster(scheduler="tcp://127.0.0.1:9", timeout_s=1.0).__enter__()
