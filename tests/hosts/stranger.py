"""A stranger's host: plain fmpy on one of our FMUs, with none of the project's code imported.

Run as a subprocess by tests/hosts/test_fmpy_host.py, so that a crash fails one test, not the suite:

    python stranger.py repeat FMU RUNS SPEC      # simulate_fmu RUNS times, parameters cycled
    python stranger.py once FMU SPEC INDEX        # the run INDEX of `repeat`, alone in this process
    python stranger.py pair FMU SPEC              # two instances alive at once, stepped alternately
    python stranger.py reset FMU SPEC             # fmi2Reset, then a second run
    python stranger.py bad FMU SPEC               # a refused parameter, terminate, free, a new instance

SPEC is JSON: {"parameter": name, "values": [...], "start": {name: value}, "input": name, "stop": t}.
Each command prints one JSON line: result digests (sha256 of the result array's bytes), statuses,
resident memory.
"""
import hashlib
import json
import resource
import sys

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

STEP = 0.01


def rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def digest(array):
    return hashlib.sha256(np.ascontiguousarray(array).tobytes()).hexdigest()


def start_values(spec, index):
    values = dict(spec.get("start", {}))
    if spec.get("parameter"):
        values[spec["parameter"]] = spec["values"][index % len(spec["values"])]
    return values


def simulate(path, spec, index):
    result = simulate_fmu(path, stop_time=spec.get("stop", 0.05), output_interval=STEP,
                          start_values=start_values(spec, index))
    return digest(result)


def repeat(path, runs, spec):
    digests, memory = [], {}
    for index in range(runs):
        digests.append(simulate(path, spec, index))
        if index + 1 in (20, runs):
            memory[index + 1] = rss_mb()
    return {"digests": digests, "rss_mb": memory}


class Instance:
    """One instance through fmpy's FMU2Slave, initialized with start values."""

    def __init__(self, unzipdir, description, name, values, initialize=True):
        self.variables = {v.name: v for v in description.modelVariables}
        self.fmu = FMU2Slave(guid=description.guid, unzipDirectory=unzipdir,
                             modelIdentifier=description.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.values = values
        if initialize:
            self.initialize()

    def initialize(self):
        self.fmu.setupExperiment(startTime=0.0)
        self.set(self.values)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.time = 0.0

    def set(self, values):
        for name, value in values.items():
            variable = self.variables[name]
            setter = {"Real": self.fmu.setReal, "Integer": self.fmu.setInteger, "Boolean": self.fmu.setBoolean,
                      "String": self.fmu.setString}[variable.type]
            setter([variable.valueReference], [value])

    def outputs(self):
        refs = [v.valueReference for v in self.variables.values() if v.causality == "output" and v.type == "Real"]
        return self.fmu.getReal(refs)

    def step(self, inputs):
        self.set(inputs)
        self.fmu.doStep(self.time, STEP)
        self.time += STEP
        return self.outputs()


def input_sequence(spec, offset):
    """Different input values for each instance (offset), where the FMU has an input to drive."""
    name = spec.get("input")
    return [({name: 0.1 * offset * np.sin(k)} if name else {}) for k in range(5)]


def trajectory(instance, inputs):
    return [instance.step(u) for u in inputs]


def pair(path, spec):
    unzipdir = extract(path)
    description = read_model_description(unzipdir)
    alone = []
    for offset in (1, 2):
        instance = Instance(unzipdir, description, f"alone{offset}", start_values(spec, offset))
        alone.append(digest(np.array(trajectory(instance, input_sequence(spec, offset)))))
        instance.fmu.terminate()
        instance.fmu.freeInstance()
    a, b = (Instance(unzipdir, description, f"together{o}", start_values(spec, o)) for o in (1, 2))
    rows_a, rows_b = [], []
    for u_a, u_b in zip(input_sequence(spec, 1), input_sequence(spec, 2)):
        rows_a.append(a.step(u_a))
        rows_b.append(b.step(u_b))
    together = [digest(np.array(rows_a)), digest(np.array(rows_b))]
    for instance in (a, b):
        instance.fmu.terminate()
        instance.fmu.fmi2FreeInstance(instance.fmu.component)
    return {"alone": alone, "together": together}


def reset(path, spec):
    unzipdir = extract(path)
    description = read_model_description(unzipdir)
    instance = Instance(unzipdir, description, "resettable", start_values(spec, 1))
    runs = []
    for _ in range(2):
        runs.append(digest(np.array(trajectory(instance, input_sequence(spec, 1)))))
        instance.fmu.reset()
        instance.initialize()
    instance.fmu.terminate()
    instance.fmu.freeInstance()
    return {"runs": runs}


def status_of(call, *args):
    """The FMI status of a call through fmpy (which raises FMICallException for anything worse than warning)."""
    try:
        call(*args)
        return 0
    except FMICallException as err:
        return err.status


def bad(path, spec):
    """The refused parameter (spec["bad"]), then fmi2Terminate and fmi2FreeInstance, then a good instance."""
    unzipdir = extract(path)
    description = read_model_description(unzipdir)
    refused = Instance(unzipdir, description, "refused", dict(start_values(spec, 0), **spec["bad"]), initialize=False)
    statuses = {"initialize": status_of(refused.initialize),
                "terminate": status_of(refused.fmu.fmi2Terminate, refused.fmu.component)}
    refused.fmu.fmi2FreeInstance(refused.fmu.component)
    good = Instance(unzipdir, description, "after", start_values(spec, 1))
    statuses["after"] = digest(np.array(trajectory(good, input_sequence(spec, 1))))
    good.fmu.terminate()
    good.fmu.freeInstance()
    return statuses


def main(argv):
    command, path = argv[1], argv[2]
    if command == "repeat":
        report = repeat(path, int(argv[3]), json.loads(argv[4]))
    elif command == "once":
        report = {"digest": simulate(path, json.loads(argv[3]), int(argv[4]))}
    else:
        report = {"pair": pair, "reset": reset, "bad": bad}[command](path, json.loads(argv[3]))
    report["project_modules"] = sorted(m for m in sys.modules if m.split(".")[0] in ("system", "components")
                                       and not getattr(sys.modules[m], "__file__", "").count("/resources/"))
    print(json.dumps(report))


if __name__ == "__main__":
    main(sys.argv)
