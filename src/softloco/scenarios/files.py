"""The model files shipped with softloco: the paper's two applications, the MAV under its hover
controller and the swimming eel as data (``mav-hovering.toml``,
``mav-hovering-controlled.toml``, ``dead-fish-kvs.toml``, ``eel-swimming.toml``, next to this
module)."""

from importlib import resources

from softloco.errors import ModelError, field_error


def shipped_files():
    """{name: path} of the shipped model files (name: the file's stem, e.g. 'mav-hovering')."""
    folder = resources.files("softloco.scenarios")
    return {entry.name.removesuffix(".toml"): entry for entry in folder.iterdir()
            if entry.name.endswith(".toml")}


def scenario_file(name):
    """The path of the shipped model file ``name`` ('mav-hovering',
    'mav-hovering-controlled', 'dead-fish-kvs', 'eel-swimming', ...)."""
    files = shipped_files()
    if name not in files:
        raise field_error(ModelError, "model file", name, f"must be one of {sorted(files)}")
    return files[name]
