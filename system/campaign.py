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

A run that fails (an FMU refuses its parameters, a fault while stepping) is a
row with status "failed" and its error; the campaign goes on. Ctrl-C stops it
and keeps the rows that finished. The same seed gives the same draws and the
same table whatever the number of workers (see `system.vary`).
"""
import logging
import math
import time as clock
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import read_model_description

from system import vary as vary_module
from system.errors import MasterError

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


def nominal_parameters(description):
    """instance -> {parameter: value bound in the description, else the FMU's start value}."""
    result = {}
    for component in description.elements:
        md = read_model_description(str(description.fmu_path(component)))
        values = {}
        for var in md.modelVariables:
            if var.causality == "parameter":
                values[var.name] = _typed(var.type, var.start)
        values.update(component.parameterBindings)
        result[component.name] = values
    return result


def _typed(kind, start):
    if start is None:
        return None
    if kind == "Real":
        return float(start)
    if kind == "Integer":
        return int(start)
    if kind == "Boolean":
        return start in (True, "true", "1", 1)
    return start


def plan(description, varies, runs, seed):
    """Resolve the specs against the system and draw every run's parameters (no run executes)."""
    nominal = nominal_parameters(description)
    targets = vary_module.resolve([vary_module.parse_vary(v) if isinstance(v, str) else v for v in varies],
                                  lambda instance: nominal[instance])
    draws = [vary_module.draw(targets, seed, i) for i in range(runs)]
    return [f"{instance}.{name}" for _, instance, name, _ in targets], draws


def run_one(description, run_index, parameters, stop_time=None, step=None):
    """One co-simulation with `parameters` bound; a row for the table. Never raises for a failed run."""
    global _WORKER_SESSION
    import system
    if _WORKER_SESSION is None:
        _WORKER_SESSION = system.Session()   # one per worker process: FMUs extracted and loaded once
    started = clock.perf_counter()
    row = {"run": run_index, "parameters": dict(parameters)}
    try:
        result = system.run(description.with_overrides(parameters), stop_time=stop_time, step=step,
                            session=_WORKER_SESSION)
        row.update(status="ok", metrics=_numeric(result.summary.get("metrics") or _final_values(result.data)))
    except MasterError as err:
        partial = getattr(err, "result", None)
        metrics = _numeric(partial.summary.get("metrics", {})) if partial is not None else {}
        lines = [line.strip() for line in str(err).splitlines() if line.strip()]
        row.update(status="failed", error=" | ".join(lines)[:1000], metrics=metrics)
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
             stop_time=None, step=None, out_dir=None, progress=False):
    """Run a campaign; return a `CampaignTable` (also written to out_dir/campaign.csv with plots).

    client : a `distributed.Client`, a scheduler address, or None for a local cluster of `workers` processes.
    serial : run in this process, one after the other, without Dask (the reference for reproducibility).
    """
    import system
    description = (system.load_system(system_or_description) if isinstance(system_or_description, (str, Path))
                   else system_or_description)
    names, draws = plan(description, vary, runs, seed)
    table = CampaignTable(parameters=names)
    bar = _bar(runs) if progress else None
    try:
        if serial:
            for i, parameters in enumerate(draws):
                table.rows.append(run_one(description, i, parameters, stop_time, step))
                bar and bar.update(1)
        else:
            _run_on_dask(description, draws, table, client, workers, stop_time, step, bar)
    except KeyboardInterrupt:
        table.interrupted = True
    finally:
        if bar is not None:
            bar.close()
    if out_dir is not None:
        from system.campaign_plots import write_outputs
        write_outputs(table, Path(out_dir))
    return table


def _bar(runs):
    from tqdm import tqdm
    return tqdm(total=runs, unit="run")


def _run_on_dask(description, draws, table, client, workers, stop_time, step, bar):
    from distributed import Client, LocalCluster, as_completed
    own = None
    if client is None:
        own = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.WARNING)
        client = Client(own)
    elif isinstance(client, str):
        client = Client(client)
    try:
        futures = [client.submit(run_one, description, i, p, stop_time, step, pure=False)
                   for i, p in enumerate(draws)]
        try:
            for future in as_completed(futures):
                table.rows.append(future.result())
                bar and bar.update(1)
        except KeyboardInterrupt:
            client.cancel(futures)
            raise
    finally:
        if own is not None:
            client.close()
            own.close()
