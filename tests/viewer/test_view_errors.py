"""softloco view and animate on a missing, truncated or foreign file: one line naming the file,
exit code 2, no traceback; bad options likewise."""

import pytest

from softloco.cli import main


@pytest.fixture
def bad_files(short_result, tmp_path):
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(short_result.read_bytes()[:4096])
    foreign = tmp_path / "notes.h5"
    foreign.write_text("not a result file\n")
    return {"missing": tmp_path / "missing.h5", "truncated": truncated, "foreign": foreign}


@pytest.mark.parametrize("kind", ["missing", "truncated", "foreign"])
@pytest.mark.parametrize("command", [["view"], ["view", "--export", "x.html"], ["animate"]])
def test_bad_file_exits_2_naming_it(bad_files, capsys, kind, command, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main([*command, str(bad_files[kind])]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("softloco: error: path = ") and str(bad_files[kind]) in err
    assert not (tmp_path / "x.html").exists()


@pytest.mark.parametrize("argv", [["view", "r.h5", "--port", "0"], ["view", "r.h5", "--port", "x"],
                                  ["view", "r.h5", "--speed", "nan"],
                                  ["animate", "r.h5", "--frames", "-3"]])
def test_bad_options_exit_2(capsys, argv):
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert argv[2] in err and "Traceback" not in err


def test_a_result_without_its_model_cannot_be_drawn(short_result):
    from softloco.errors import SoftlocoError
    from softloco.io.results import load_result
    from softloco.viz.viewer import load_scenes

    with pytest.raises(SoftlocoError, match="carries no model"):
        load_scenes(load_result(short_result, model=False))


def test_scenario_options_that_do_not_rebuild_the_loads_are_named(short_result):
    from dataclasses import replace

    from softloco.errors import SoftlocoError
    from softloco.io.results import load_result
    from softloco.viz.viewer import load_scenes

    trajectory = load_result(short_result)
    metadata = {"scenario": {"name": "mav-hovering", "parameters": {"wingspan": 1.0}}}
    with pytest.raises(SoftlocoError, match=r"metadata\['scenario'\] = 'mav-hovering': cannot "
                                            r"rebuild the run's loads"):
        load_scenes(replace(trajectory, metadata=metadata))
