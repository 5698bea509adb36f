"""Co-simulation master for FMI 2.0 co-simulation FMUs (knows FMI, never robots).

Python API::

    import system
    desc = system.load_system("loop")            # system/systems/loop.toml, or a .toml/.ssd/.ssp path
    desc.set_parameter("gain.k", -2.0)           # or desc.with_overrides({"gain.k": -2.0})
    result = system.run(desc, stop_time=1.0, step=0.01, algorithm="gauss-seidel")
    result.data["integrator.x"], result.summary["wall_time"]

`run(..., out_dir=DIR)` also writes DIR/results.csv, DIR/summary.json and
plots; without `out_dir` nothing is written. Reuse one `Session` (extracted
FMUs, loaded libraries) across many runs: `run(desc, session=session)`.
"""
from pathlib import Path

from system.description import Component, Connection, DefaultExperiment, SystemDescription
from system.errors import DescriptionError, FmuFault, Interrupted, MasterError, OutputError, UsageError, WiringError
from system.execution import RunResult, run
from system.runtime import Session

SYSTEMS = Path(__file__).resolve().parent / "systems"

__all__ = ["Component", "Connection", "DefaultExperiment", "SystemDescription", "DescriptionError",
           "FmuFault", "Interrupted", "MasterError", "OutputError", "UsageError", "WiringError", "RunResult",
           "Session", "run", "load_system", "list_systems", "SYSTEMS"]


def list_systems():
    """Names of the systems in system/systems/, sorted."""
    return sorted(p.stem for p in SYSTEMS.glob("*.toml"))


def load_system(name_or_path):
    """A `SystemDescription` from a system name or a .toml, .ssd or .ssp path."""
    path = Path(name_or_path)
    suffix = path.suffix.lower()
    if suffix == ".fmu":
        raise DescriptionError(f"{path}: an FMU is not a system; write a .toml with one [instances.NAME] table "
                               f"for it (python -m system describe {path} lists its variables)")
    if suffix not in (".toml", ".ssd", ".ssp"):
        path = SYSTEMS / f"{name_or_path}.toml"
        if not path.is_file():
            known = ", ".join(list_systems()) or "none"
            raise DescriptionError(f"no system {str(name_or_path)!r} in {SYSTEMS} (known: {known}) "
                                   "and not a .toml/.ssd/.ssp path")
    if not path.is_file():
        raise DescriptionError(f"{path}: {'is a folder' if path.is_dir() else 'no such file'}")
    suffix = path.suffix.lower()
    if suffix == ".toml":
        from system.toml_format import read_toml
        return read_toml(path)
    from system import ssp
    return ssp.read_ssp(path) if suffix == ".ssp" else ssp.read_ssd(path)
