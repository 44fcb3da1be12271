"""Result files carry their model: load_result rebuilds it from the description of its
construction (identical dynamics), so that readouts work from the file alone; a model that
cannot be described (a Python function in it) is written without one."""

import json

import numpy as np
import pytest

import softloco
from softloco.bodies import Beam, CircularSection, beam_shape_series
from softloco.errors import SoftlocoError
from softloco.io import construction
from softloco.io.modelfile import load_model_file
from softloco.io.results import load_result
from tests.consistency import test_urdf_composition as urdf_case
from tests.consistency.same_dynamics import assert_same_dynamics
from tests.modelfile.test_round_trip import URDF_TEXT, python_model, python_run


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """The round-trip test's Python model, its run, and the run's result file."""
    model = python_model()
    trajectory = python_run(model)
    path = tmp_path_factory.mktemp("result") / "robot.h5"
    trajectory.save(path)
    return model, trajectory, path


def test_load_result_rebuilds_the_model(saved):
    model, trajectory, path = saved
    loaded = load_result(path)
    assert_same_dynamics(loaded.model, model)
    assert trajectory.model is model and load_result(path, model=False).model is None


def test_readouts_work_from_the_file_alone(saved):
    model, trajectory, path = saved
    loaded = load_result(path)
    X = np.linspace(0.0, 0.3, 7)
    for beam, abscissae in (("tail", X), ("fin", X * 0.08 / 0.3)):
        expected = beam_shape_series(model, trajectory, beam, abscissae)
        got = beam_shape_series(loaded.model, loaded, beam, abscissae)
        for a, b in zip(got, expected, strict=True):
            np.testing.assert_array_equal(a, b)


def test_the_description_is_json_of_builder_calls(saved):
    _, _, path = saved
    description = load_result(path, model=False).metadata["model_construction"]
    assert json.loads(json.dumps(description)) == description
    assert [call["call"] for call in description["calls"]][:3] == ["add_base", "add_body",
                                                                 "add_body"]
    joint = description["calls"][1]["arguments"]["joint"]
    assert joint["kind"] == "ExponentialJoint" and joint["stiffness"] == [[2.0]]


def test_a_model_with_a_python_function_is_saved_without_its_model(tmp_path):
    b = softloco.ModelBuilder(gravity=(0, 0, 0))
    b.add_base("hub", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    b.add_beam("rod", Beam(0.1, CircularSection(lambda X: 0.01 + 0 * X), density=1000,
                           young_modulus=1e6, shear_modulus=3e5), parent="hub")
    model = b.build()
    path = tmp_path / "rod.h5"
    softloco.simulate(model, softloco.State.at_rest(model), 1e-3, samples=2,
                      progress=False).save(path)
    loaded = load_result(path)
    assert loaded.model is None
    error = loaded.metadata["model_construction"]["error"]
    assert "add_beam(..., beam=...).section.radius" in error and "cannot be described" in error


def test_a_description_that_cannot_be_replayed_is_an_error_naming_the_file(saved, tmp_path,
                                                                         monkeypatch):
    model, trajectory, _ = saved
    described = construction.describe_model(model)
    described["calls"][1]["arguments"]["joint"]["kind"] = "HingeJoint"
    monkeypatch.setattr(construction, "describe_model", lambda model: described)
    path = tmp_path / "bad.h5"
    trajectory.save(path)
    with pytest.raises(SoftlocoError) as info:
        load_result(path)
    assert str(path) in str(info.value) and "HingeJoint" in str(info.value)
    assert "model=False" in str(info.value)
    assert load_result(path, model=False).model is None


def test_a_urdf_robot_comes_back_without_its_urdf_file(tmp_path):
    urdf = tmp_path / urdf_case.ARM.name
    urdf.write_text(urdf_case.ARM.read_text())
    (tmp_path / "arm.toml").write_text(URDF_TEXT.replace("duration = 1.0", "duration = 1e-3"))
    spec = load_model_file(tmp_path / "arm.toml")
    spec.simulate(output=tmp_path / "arm.h5", samples=2, progress=False)
    urdf.unlink()
    loaded = load_result(tmp_path / "arm.h5")
    assert_same_dynamics(loaded.model, urdf_case.arm_by_hand())
    assert loaded.metadata["model_file"]["text"] == spec.text


def test_print_shows_a_summary(saved):
    _, trajectory, _ = saved
    text = str(trajectory)
    assert text == repr(trajectory) and "\n" not in text and len(text) < 300
    assert text.startswith("Trajectory(completed, 11 samples, t = 0 .. 0.002 s, 12 bodies, "
                           "25 coordinates, 200 steps")
    assert "array" not in text and "13 in all" in text


def test_a_model_not_made_by_a_builder_has_no_description():
    model = python_model()
    model.construction = ()
    with pytest.raises(softloco.ModelError, match="was not made by a ModelBuilder"):
        construction.describe_model(model)
