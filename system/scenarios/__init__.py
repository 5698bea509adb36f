"""Scenario hooks: per-system metrics and plots, looked up by system name.

A system names its scenario in its description (`scenario = "tracking"` in
TOML, the `scenario` attribute of our SSP annotation): the module
`system/scenarios/NAME.py`. A copied or renamed description keeps it; a
system without one gets generic plots. The module defines

``summarize(results, out_dir) -> dict``
    `results` is the run's numpy structured array (field `time`, then one
    float64 field per recorded `<instance>.<variable>`), `out_dir` the run's
    output folder (a `pathlib.Path`) or None when the caller asked for no
    files: then compute the metrics and write nothing. The returned dict
    (JSON-serialisable) is stored under `"metrics"` in summary.json and in
    `RunResult.summary`. It runs also after a fault, on the rows kept.

``variants`` (optional) : dict
    Maps a case key (e.g. 1..4, given on the command line as `--case 2`) to
    overrides of the description: a dict with any of `parameters`
    (``{"inst.var": value}``), `stop_time`, `step`, `algorithm`.

Without a scenario module the run writes one generic plot (`results.png`).
The scenario must not import `components`: it sees only recorded data.
"""
import importlib
import pkgutil
import re

from system.errors import DescriptionError

VARIANT_KEYS = {"parameters", "stop_time", "step", "algorithm"}


def known():
    """Names of the scenario modules in this package, sorted."""
    return sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))


def load(name):
    """The scenario module of system `name`, or None if there is none."""
    if not name or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        return None
    try:
        return importlib.import_module(f"{__name__}.{name}")
    except ModuleNotFoundError as err:
        if err.name == f"{__name__}.{name}":
            return None
        raise


def variant(name, case):
    """The overrides of case `case` of scenario `name` (the keys are compared as text)."""
    if name is None:
        raise DescriptionError(f"--case {case}: the system names no scenario, so it has no cases")
    module = load(name)
    cases = getattr(module, "variants", None) or {}
    for key, value in cases.items():
        if str(key) == str(case):
            unknown = set(value) - VARIANT_KEYS
            if unknown:
                raise DescriptionError(f"scenario {name} case {case}: unknown key(s) {sorted(unknown)}")
            return value
    known = ", ".join(str(k) for k in cases) or "none"
    raise DescriptionError(f"system {name} has no case {case!r} (cases: {known})")
