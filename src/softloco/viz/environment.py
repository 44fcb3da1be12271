"""The loads of a stored run, rebuilt from its result file's metadata: what the viewer and the
animations need to draw wings (the chord of an aerodynamic load) and the flow (the flow of a
hydrodynamic load).

A result file stores the model's construction (:mod:`softloco.io.construction`) but only a
textual description of the loads. The loads are rebuilt from what the run wrote besides: the
text of the model file it ran (``metadata["model_file"]``, written by ``softloco run
robot.toml``) or the options of one of the shipped scenarios (``metadata["scenario"]``). Any
other run (a user's own ``simulate`` call) has no loads to draw: its bodies are still drawn.
"""

from pathlib import Path

from softloco.errors import SoftlocoError, field_error


def run_loads(trajectory):
    """The loads (list) of the run of ``trajectory``, rebuilt from its metadata: [] when the
    metadata do not say how (a user's own run) or when the model file's text no longer reads
    (a URDF it includes moved: the model itself is rebuilt from the result file); a
    scenario's options that do not rebuild its loads are a :class:`SoftlocoError`."""
    metadata = trajectory.metadata
    source = metadata.get("model_file")
    if isinstance(source, dict) and isinstance(source.get("text"), str):
        from softloco.io.modelfile import loads_model_file

        where = Path(str(source.get("source", "."))).parent
        try:
            return list(loads_model_file(source["text"], str(source.get("source")), where).loads)
        except SoftlocoError:    # a URDF that moved since the run: the bodies are still drawn
            return []
    scenario = metadata.get("scenario")
    rebuild = _SCENARIOS.get(scenario.get("name")) if isinstance(scenario, dict) else None
    if rebuild is None:
        return []
    try:
        return rebuild(scenario)
    except (KeyError, TypeError, ValueError, SoftlocoError) as error:
        raise field_error(SoftlocoError, "metadata['scenario']", scenario.get("name"),
                          f"cannot rebuild the run's loads ({type(error).__name__}: {error})"
                          ) from None


def _mav_loads(scenario):
    from softloco.scenarios import mav_hovering

    p = mav_hovering.MavParameters(**scenario["parameters"])
    return list(mav_hovering.aerodynamic_loads(p, scenario["coefficients"],
                                               scenario["rotational"], scenario["added_mass"]))


def _fish_loads(scenario):
    from softloco.scenarios import dead_fish_kvs

    p = dead_fish_kvs.FishParameters(**scenario["parameters"])
    return list(dead_fish_kvs.loads(p, p.street(scenario["vortices"]), scenario["wake"],
                                    scenario["flow_couple"], scenario["drag"],
                                    scenario["friction_coefficient"],
                                    scenario["form_coefficient"]))


def _eel_loads(scenario):
    from softloco.scenarios import eel_swimming

    p = eel_swimming.EelParameters(**scenario["parameters"])
    return list(eel_swimming.loads(p, scenario["drag"], scenario["friction_coefficient"],
                                   scenario["form_coefficient"], scenario["flow_couple"]))


_SCENARIOS = {"mav-hovering": _mav_loads, "dead-fish-kvs": _fish_loads,
              "eel-swimming": _eel_loads}
