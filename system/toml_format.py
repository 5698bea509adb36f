"""Read the project's hand-written TOML system descriptions.

Format (top-level keys must come before the first table, as TOML requires)::

    name = "loop"                      # optional, defaults to the file name
    connections = ["integrator.x -> gain.u", "gain.y -> integrator.u"]
    break_loops = []                   # connections evaluated with the previous value
    record = ["integrator.*", "gain.y"]  # fnmatch wildcards; default: every output

    [experiment]
    start_time = 0.0
    stop_time = 1.0
    step = 0.01                        # base communication step h
    algorithm = "jacobi"               # or "gauss-seidel"
    order = ["integrator", "gain"]     # optional explicit Gauss-Seidel order
    feedthrough = "propagated"         # or "sampled": exchange after the steps, like libcosim

    [instances.integrator]
    fmu = "Integrator.fmu"             # relative to this file, else to fmus/
    step_multiple = 1                  # communicates every step_multiple * step
    parameters = { x0 = 1.0 }

`scenario = "NAME"` selects `system/scenarios/NAME.py` (default: the file name).
"""
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: the same parser, as the `tomli` package
    import tomli as tomllib

from system.description import Component, Connection, DefaultExperiment, SystemDescription
from system.errors import DescriptionError

TOP_KEYS = {"name", "description", "connections", "break_loops", "record", "scenario",
            "experiment", "instances"}
EXPERIMENT_KEYS = {"start_time", "stop_time", "step", "algorithm", "order", "feedthrough"}
INSTANCE_KEYS = {"fmu", "step_multiple", "parameters"}


def read_toml(path):
    """Read a TOML system description into a `SystemDescription`."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as err:
        raise DescriptionError(f"{path}: {err}") from None
    _reject_unknown(path, "top level", data, TOP_KEYS)
    experiment = data.get("experiment", {})
    _reject_unknown(path, "[experiment]", experiment, EXPERIMENT_KEYS)
    description = SystemDescription(
        name=data.get("name", path.stem),
        elements=[_component(path, name, table) for name, table in data.get("instances", {}).items()],
        connections=[Connection.parse(text) for text in data.get("connections", [])],
        defaultExperiment=DefaultExperiment(float(experiment.get("start_time", 0.0)),
                                            float(experiment.get("stop_time", 1.0))),
        baseStepSize=float(experiment.get("step", 1e-2)),
        algorithm=experiment.get("algorithm", "jacobi"),
        executionOrder=experiment.get("order"),
        loopBreaks=[Connection.parse(text) for text in data.get("break_loops", [])],
        feedthrough=experiment.get("feedthrough", "propagated"),
        recorded=list(data.get("record", [])),
        baseDirectory=path.resolve().parent,
        scenario=data.get("scenario", path.stem))
    if not description.elements:
        raise DescriptionError(f"{path}: no [instances.NAME] table")
    return description


def _component(path, name, table):
    """One `[instances.NAME]` table as a `Component`."""
    _reject_unknown(path, f"[instances.{name}]", table, INSTANCE_KEYS)
    if "fmu" not in table:
        raise DescriptionError(f"{path}: [instances.{name}] has no 'fmu' key")
    multiple = table.get("step_multiple", 1)
    if not isinstance(multiple, int) or multiple < 1:
        raise DescriptionError(f"{path}: instances.{name}.step_multiple must be an integer >= 1, got {multiple!r}")
    return Component(name, table["fmu"], dict(table.get("parameters", {})), multiple)


def _reject_unknown(path, where, table, allowed):
    """A misspelt key would otherwise be ignored silently: name it."""
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise DescriptionError(f"{path}: unknown key(s) {', '.join(unknown)} in {where}; "
                               f"allowed: {', '.join(sorted(allowed))}")
