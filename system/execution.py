"""One co-simulation run, from a checked description to results, summary and plots.

`run(...)` checks the description (nothing is instantiated if it is wrong),
instantiates every component once, initializes, steps to the stop time and
always terminates and frees every instance, also after a fault or Ctrl-C.
With `out_dir` it writes `results.csv` (streamed), `summary.json` and plots;
without it, it touches no file.
"""
import json
import math
import time as clock
from dataclasses import dataclass, field
from pathlib import Path

from system import checks, scenarios
from system.algorithms import ALGORITHMS
from system.errors import FmuFault, Interrupted
from system.master import FATAL
from system.results import Recorder, ResultWriter, structured
from system.runtime import default_session
from system.wiring import Instance, build_wiring


@dataclass
class RunResult:
    """What a run produced: `data` (structured array, `time` first), `summary` (dict), `out_dir`."""

    data: object
    summary: dict
    out_dir: Path = None
    columns: list = field(default_factory=list)


def prepare(description, stop_time=None, step=None, algorithm=None):
    """The description with the run's overrides applied (a copy; the original is untouched)."""
    fields = {}
    if stop_time is not None:
        fields["defaultExperiment"] = type(description.defaultExperiment)(
            description.defaultExperiment.startTime, float(stop_time))
    if step is not None:
        fields["baseStepSize"] = float(step)
    if algorithm is not None:
        fields["algorithm"] = algorithm
    return description.with_overrides(**fields)


def step_count(description):
    """Number of base steps from start to stop time (the last one may end past the stop time)."""
    span = description.defaultExperiment.stopTime - description.defaultExperiment.startTime
    return max(0, math.ceil(span / description.baseStepSize - 1e-9))


def run(description, stop_time=None, step=None, algorithm=None, out_dir=None, session=None, progress=False):
    """Run `description`; return a `RunResult` or raise `WiringError` / `FmuFault`.

    Parameters
    ----------
    description : SystemDescription
    stop_time, step, algorithm : optional overrides of the description's values
    out_dir : path or None
        Where results.csv, summary.json and plots go; None writes nothing.
    session : runtime.Session or None
        Extraction cache and library pool; the process-wide one by default.
    progress : bool
        Show a tqdm progress bar once the run has lasted a second.
    """
    description = prepare(description, stop_time, step, algorithm)
    session = session or default_session()
    models, problems = checks.load_models(description, session)
    checks.check(description, models, problems)
    out_dir = Path(out_dir) if out_dir is not None else None
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
    instances = _instantiate(description, session)
    try:
        result, fault = _simulate(description, models, instances, out_dir, progress)
    finally:
        for inst in instances.values():
            session.release(inst.slave, fatal=inst.status == FATAL)
    _finish(description, result, out_dir)
    if fault is not None:
        fault.result = result
        raise fault
    return result


def _instantiate(description, session):
    """Instantiate every component; on a failure free the ones already made and name the culprit."""
    instances = {}
    for component in description.elements:
        try:
            slave, log = session.instantiate(description.fmu_path(component), component.name)
        except Exception as err:  # fmpy raises a bare Exception when fmi2Instantiate returns NULL
            for inst in instances.values():
                session.release(inst.slave)
            raise FmuFault(component.name, "fmi2Instantiate", description.defaultExperiment.startTime,
                           3, [str(err)]) from None
        instances[component.name] = Instance(component.name, slave, log, component.stepMultiple)
    return instances


def _simulate(description, models, instances, out_dir, progress):
    """Initialize and step; returns (RunResult, fault or None). Always terminates the instances."""
    wiring = build_wiring(description, models, instances)
    n_steps = step_count(description)
    writer = ResultWriter(out_dir / "results.csv", wiring.columns) if out_dir is not None else None
    bar = _progress_bar(n_steps) if progress else None
    recorder = Recorder(n_steps + 1, len(wiring.columns), writer, bar)
    master = ALGORITHMS[description.algorithm](description, models, wiring, recorder)
    fault, started = None, clock.perf_counter()
    try:
        master.initialize(description.defaultExperiment.stopTime)
        for _ in range(n_steps):
            master.step()
    except FmuFault as err:
        fault = err
    except KeyboardInterrupt:
        fault = Interrupted(master.time(master.k))
    finally:
        master.terminate()
        recorder.flush()
        for closing in (writer, bar):
            if closing is not None:
                closing.close()
    wall = clock.perf_counter() - started
    data = structured(recorder.data[:recorder.rows], wiring.columns)
    return RunResult(data, _summary(description, master, fault, wall, recorder.rows), out_dir, wiring.columns), fault


def _progress_bar(n_steps):
    from tqdm import tqdm
    return tqdm(total=n_steps + 1, unit="step", delay=1.0, leave=False)


def _summary(description, master, fault, wall, rows):
    """The run's summary: status, wall time, real-time factor, steps; fault details if any."""
    simulated = master.time(master.k) - master.t0
    summary = {
        "system": description.name, "status": "ok" if fault is None else fault.status_name,
        "algorithm": description.algorithm, "base_step": description.baseStepSize,
        "start_time": master.t0, "end_time": master.time(master.k), "steps": master.k, "rows": rows,
        "instances": len(master.instances), "wall_time": wall,
        "real_time_factor": simulated / wall if wall > 0 else None}
    if fault is not None:
        summary["fault"] = {"instance": fault.instance, "call": fault.call, "time": fault.time,
                            "status": fault.status_name, "log": fault.log[-20:]}
    return summary


def _finish(description, result, out_dir):
    """Scenario metrics (merged into the summary), plots and summary.json."""
    module = scenarios.load(description.scenario)
    if module is not None and len(result.data):
        result.summary["metrics"] = module.summarize(result.data, out_dir)
    elif out_dir is not None and len(result.data):
        from system import plots  # matplotlib only when a plot is wanted: workers import `system` often
        plots.plot_all(result.data, out_dir / "results.png", title=description.name)
    if out_dir is not None:
        (out_dir / "summary.json").write_text(json.dumps(result.summary, indent=2, default=str) + "\n")
