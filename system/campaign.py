"""Campaigns: many co-simulations of one system with perturbed parameters, on Dask.

    from system.campaign import campaign
    table = campaign("tracking", runs=200, vary=["controller.*.mass=scale(uniform(0.9, 1.1))"], seed=1)

Each run is one full co-simulation (`system.run`) in a Dask worker process; by
default a local cluster of worker processes on this machine, or any cluster
given as a `distributed.Client` (or its scheduler address). Every worker keeps
one `system.Session` for all the runs it executes, so each FMU is extracted and
its library loaded once per worker process, not once per run (instances are
created per run: pythonfmu 0.7.0 has no fmi2Reset in Python, so a fresh
instance is the only way back to a clean initial state).

Everything is checked before the first run: the system (as for a run, with
its nominal values), every run's drawn values against their variables' types
(an Integer parameter drawn from a continuous distribution is refused), the
output folder, and the Dask scheduler (it must answer within
`SCHEDULER_TIMEOUT` seconds).

A run that fails (an FMU refuses its parameters, a fault while stepping) is a
row with status "failed" and its error; the campaign goes on. Ctrl-C (or
SIGTERM) stops it: a serial campaign at the running run's next communication
point, a Dask campaign within a second or two (the runs in flight are
cancelled); the rows that finished are kept and written. The same seed gives
the same draws and the same table whatever the number of workers (see
`system.vary`).
"""
import logging
import math
import time as clock
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from system import interrupt
from system.archives import temporary_folder
from system import vary as vary_module
from system.errors import Interrupted, MasterError, UsageError
from system.outputs import output_folder
from system.values import CommandLineText, typed_value

SCHEDULER_TIMEOUT = 5.0   # seconds for a --scheduler address to answer
POLL = 0.2                # seconds between looks at Ctrl-C while waiting for Dask
UNGUARDED = ("If campaign() is called from a script, call it under `if __name__ == \"__main__\":`: Dask starts "
             "its worker processes by importing the main script, which must not start a campaign again.")

_WORKER_SESSION = None


@dataclass
class CampaignTable:
    """One row per run: index, drawn parameters, status, error, summary metrics."""
    rows: list = field(default_factory=list)
    parameters: list = field(default_factory=list)
    interrupted: bool = False

    @property
    def metrics(self):
        names = []
        for row in self.rows:
            names += [k for k in row.get("metrics", {}) if k not in names]
        return names

    def columns(self):
        return ["run", "status"] + self.parameters + self.metrics + ["wall_time", "error"]

    def records(self):
        """Flat dicts, sorted by run index, with every column."""
        flat = []
        for row in sorted(self.rows, key=lambda r: r["run"]):
            record = {"run": row["run"], "status": row["status"], "wall_time": row.get("wall_time", math.nan),
                      "error": row.get("error", "")}
            record.update(row["parameters"])
            record.update({m: row.get("metrics", {}).get(m, math.nan) for m in self.metrics})
            flat.append(record)
        return flat

    def column(self, name):
        return np.array([r[name] for r in self.records()], dtype=float)

    def write_csv(self, path):
        import csv
        with open(path, "w", newline="") as stream:
            writer = csv.DictWriter(stream, fieldnames=self.columns())
            writer.writeheader()
            writer.writerows(self.records())


def nominal_parameters(description, models):
    """instance -> {parameter: value bound in the description, else the FMU's start value}."""
    result = {}
    for component in description.elements:
        variables = {v.name: v for v in models[component.name].modelVariables}
        values = {name: _typed(v.type, v.start) for name, v in variables.items() if v.causality == "parameter"}
        values.update({name: typed_value(variables[name].type, value)
                       for name, value in component.parameterBindings.items()})
        result[component.name] = values
    return result


def _typed(kind, start):
    if start is None:
        return None
    try:
        return typed_value(kind, CommandLineText(start))
    except ValueError:
        return start


def plan(description, varies, runs, seed, models=None):
    """Resolve the specs against the system and draw every run's parameters (no run executes).

    Every drawn value is checked against its variable's type (`system.values`): a spec that can
    draw a value its variable cannot take is refused, naming the spec, the run and the value.
    """
    if models is None:
        from system.execution import checked
        description, models = checked(description)
    nominal = nominal_parameters(description, models)
    targets = vary_module.resolve([vary_module.parse_vary(v) if isinstance(v, str) else v for v in varies],
                                  lambda instance: nominal[instance])
    types = {f"{c.name}.{v.name}": v.type for c in description.elements for v in models[c.name].modelVariables}
    draws = [vary_module.draw(targets, seed, i) for i in range(runs)]
    for vary, instance, name, _ in targets:
        qualified = f"{instance}.{name}"
        for i, values in enumerate(draws):
            try:
                values[qualified] = typed_value(types[qualified], values[qualified])
            except ValueError as err:
                raise vary_module.VaryError(f"--vary {vary.text!r}: {qualified} is of type {types[qualified]} and "
                                            f"run {i} draws {values[qualified]!r}: {err}") from None
    return [f"{instance}.{name}" for _, instance, name, _ in targets], draws


def run_one(description, run_index, parameters, stop_time=None, step=None, algorithm=None):
    """One co-simulation with `parameters` bound; a row for the table.

    Never raises for a failed run (an unexpected exception too is a failed row, named as an internal
    error); raises `Interrupted` when Ctrl-C stops the run in this process (a serial campaign).
    """
    global _WORKER_SESSION
    import system
    if _WORKER_SESSION is None:
        _WORKER_SESSION = system.Session()   # one per worker process: FMUs extracted and loaded once
    started = clock.perf_counter()
    row = {"run": run_index, "parameters": dict(parameters)}
    try:
        result = system.run(description.with_overrides(parameters), stop_time=stop_time, step=step,
                            algorithm=algorithm, session=_WORKER_SESSION)
        row.update(status="ok", metrics=_numeric(result.summary.get("metrics") or _final_values(result.data)))
    except Interrupted:
        raise
    except MasterError as err:
        partial = getattr(err, "result", None)
        metrics = _numeric(partial.summary.get("metrics", {})) if partial is not None else {}
        lines = [line.strip() for line in str(err).splitlines() if line.strip()]
        row.update(status="failed", error=" | ".join(lines)[:1000], metrics=metrics)
    except Exception as err:  # a bug in a run must not take the finished rows with it
        logging.getLogger(__name__).exception("run %d", run_index)
        row.update(status="failed", error=f"internal error: {type(err).__name__}: {err}"[:1000], metrics={})
    row["wall_time"] = clock.perf_counter() - started
    return row


def _final_values(data):
    """Without scenario metrics, a run's metrics are the last values of its recorded variables."""
    if data is None or not len(data):
        return {}
    return {f"final.{name}": float(data[name][-1]) for name in data.dtype.names if name != "time"}


def _numeric(metrics, prefix=""):
    """The numeric metrics, nested dicts flattened to 'name.key' (strings and lists are left out)."""
    flat = {}
    for key, value in metrics.items():
        if isinstance(value, dict):
            flat.update(_numeric(value, f"{prefix}{key}."))
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            flat[f"{prefix}{key}"] = float(value)
    return flat


def campaign(system_or_description, runs, vary=(), seed=0, client=None, workers=2, serial=False,
             stop_time=None, step=None, out_dir=None, progress=False, algorithm=None):
    """Run a campaign; return a `CampaignTable` (also written to out_dir/campaign.csv with plots).

    client : a `distributed.Client`, a scheduler address, or None for a local cluster of `workers` processes.
    serial : run in this process, one after the other, without Dask (the reference for reproducibility).
    Everything is checked before the first run (module docstring); `UsageError`, `WiringError` or
    `VaryError` name what is wrong.
    """
    import system
    from system.execution import checked
    _check_counts(runs, seed, workers)
    description = (system.load_system(system_or_description) if isinstance(system_or_description, (str, Path))
                   else system_or_description)
    checked_description, models = checked(description, stop_time=stop_time, step=step, algorithm=algorithm)
    names, draws = plan(checked_description, vary, runs, seed, models)
    out_dir = output_folder(out_dir) if out_dir is not None else None
    settings = (stop_time, step, algorithm)
    table = CampaignTable(parameters=names)
    with interrupt.stop_requests():
        if serial:
            _run_serial(description, draws, table, settings, progress)
        else:
            _run_on_dask(description, draws, table, client, workers, settings, progress)
    if out_dir is not None:
        from system.campaign_plots import write_outputs
        write_outputs(table, out_dir)
    return table


def _check_counts(runs, seed, workers):
    for name, value, low in (("runs", runs, 1), ("seed", seed, 0), ("workers", workers, 1)):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise UsageError(f"{name} must be an integer >= {low}, got {value!r}")


def _bar(runs, progress):
    if not progress:
        return None
    from tqdm import tqdm
    return tqdm(total=runs, unit="run")


def _run_serial(description, draws, table, settings, progress):
    """One run after the other in this process; Ctrl-C stops the running one at a communication point."""
    bar = _bar(len(draws), progress)
    try:
        for i, parameters in enumerate(draws):
            if interrupt.requested():
                break
            table.rows.append(run_one(description, i, parameters, *settings))
            bar and bar.update(1)
    except (Interrupted, KeyboardInterrupt):
        pass
    finally:
        bar and bar.close()
    table.interrupted = bool(interrupt.requested()) or len(table.rows) < len(draws)


def _connect(client, workers):
    """(client, own cluster or None): a local cluster, or the scheduler at `client`, answering in time."""
    from distributed import Client, LocalCluster
    if client is None:
        _refuse_in_bootstrapping_worker()
        import dask
        scratch = str(temporary_folder("system-dask-"))   # Dask's scratch space, removed at exit with ours
        try:
            with interrupt.ignored_by_children(), dask.config.set({"temporary-directory": scratch}):
                cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=logging.ERROR, local_directory=scratch)
        except RuntimeError as err:
            raise UsageError(f"the local Dask cluster did not start ({err}). {UNGUARDED}") from None
        return Client(cluster), cluster
    if isinstance(client, str):
        try:
            return Client(client, timeout=SCHEDULER_TIMEOUT), None
        except (ValueError, TypeError) as err:
            raise UsageError(f"--scheduler {client!r} is not a Dask scheduler address such as tcp://HOST:8786 "
                             f"({err})") from None
        except (OSError, TimeoutError) as err:
            raise UsageError(f"--scheduler {client!r}: no Dask scheduler answered within {SCHEDULER_TIMEOUT:g} s "
                             f"({type(err).__name__}: {err})") from None
    return client, None


def _refuse_in_bootstrapping_worker():
    """A worker process importing the user's script must not start a cluster of its own."""
    import multiprocessing
    if getattr(multiprocessing.current_process(), "_inheriting", False):
        raise UsageError(f"campaign() called while a worker process was starting. {UNGUARDED}")


def _run_on_dask(description, draws, table, client, workers, settings, progress):
    """Submit every run; collect rows as they finish, looking at Ctrl-C every `POLL` seconds."""
    from distributed import as_completed
    client, own = _connect(client, workers)
    bar = _bar(len(draws), progress)
    try:
        futures = [client.submit(run_one, description, i, p, *settings, pure=False) for i, p in enumerate(draws)]
        index = {future.key: i for i, future in enumerate(futures)}
        finished = as_completed(futures)
        while not finished.is_empty() and not interrupt.requested():
            if not finished.has_ready():
                clock.sleep(POLL)
                continue
            for future in finished.next_batch(block=False):
                table.rows.append(_collect(future, index[future.key], draws))
                bar and bar.update(1)
        if len(table.rows) < len(draws):
            client.cancel(futures)
            table.interrupted = True
    except KeyboardInterrupt:
        table.interrupted = True
    finally:
        bar and bar.close()
        if own is not None:
            _close(client, own)


def _silence_dask():
    logging.getLogger("distributed").setLevel(logging.CRITICAL)


def _close(client, cluster):
    """Close our local cluster without Dask's complaints as its parts stop in turn.

    A worker busy with a cancelled run keeps sending heartbeats while the scheduler closes and logs
    "Failed to communicate with scheduler during heartbeat" with a traceback (seen under load after
    Ctrl-C): noise about a shutdown we asked for, silenced in the workers and here while it lasts.
    """
    dask_log = logging.getLogger("distributed")
    level = dask_log.level
    try:
        client.run(_silence_dask, on_error="ignore")
    except Exception:  # a worker that is gone already cannot complain either
        pass
    dask_log.setLevel(logging.CRITICAL)
    try:
        client.close()
        cluster.close()
    finally:
        dask_log.setLevel(level)


def _collect(future, run_index, draws):
    """The row a Dask future returned, or a failed row naming what Dask raised instead (a dead worker)."""
    try:
        return future.result()
    except Exception as err:  # run_one never raises: this is Dask's (KilledWorker, a lost scheduler...)
        return {"run": run_index, "parameters": dict(draws[run_index]), "status": "failed", "metrics": {},
                "error": f"Dask: {type(err).__name__}: {err}"[:1000], "wall_time": math.nan}
