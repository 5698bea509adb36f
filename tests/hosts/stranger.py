"""A stranger's host: plain fmpy on one of our FMUs, with none of the project's code imported.

Run as a subprocess by tests/hosts/test_fmpy_host.py, so that a crash fails one test, not the suite:

    python stranger.py repeat FMU RUNS SPEC      # simulate_fmu RUNS times, parameters cycled
    python stranger.py once FMU SPEC INDEX        # the run INDEX of `repeat`, alone in this process
    python stranger.py pair FMU SPEC              # two instances alive at once, stepped alternately
    python stranger.py reset FMU SPEC             # fmi2Reset, then a second run
    python stranger.py bad FMU SPEC               # a refused parameter, terminate, free, a new instance
    python stranger.py state FMU SPEC             # FMU state saved, restored, serialized into another instance
    python stranger.py series FMU STOP STEP       # one simulate_fmu: every output's values, as lists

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
from fmpy.fmi3 import FMU3Slave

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
    """One instance through fmpy's FMU2Slave or FMU3Slave (by the FMU's version), initialized with start values."""

    def __init__(self, unzipdir, description, name, values, initialize=True):
        self.variables = {v.name: v for v in description.modelVariables}
        self.fmi3 = description.fmiVersion.startswith("3")
        kind = FMU3Slave if self.fmi3 else FMU2Slave
        self.fmu = kind(guid=description.guid, unzipDirectory=unzipdir,
                        modelIdentifier=description.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.values = values
        if initialize:
            self.initialize()

    def initialize(self):
        if self.fmi3:
            self.set(self.values)
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.setupExperiment(startTime=0.0)
            self.set(self.values)
            self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.time = 0.0

    def set(self, values):
        for name, value in values.items():
            variable = self.variables[name]
            setter = {"Real": "setReal", "Float64": "setFloat64", "Integer": "setInteger", "Int32": "setInt32",
                      "Boolean": "setBoolean", "String": "setString"}[variable.type]
            getattr(self.fmu, setter)([variable.valueReference], [value])

    def outputs(self):
        refs = [v.valueReference for v in self.variables.values()
                if v.causality == "output" and v.type in ("Real", "Float64")]
        return self.fmu.getFloat64(refs) if self.fmi3 else self.fmu.getReal(refs)

    def step(self, inputs):
        self.set(inputs)
        self.fmu.doStep(self.time, STEP)
        self.time += STEP
        return self.outputs()

    def terminate_status(self):
        """fmiXTerminate's status, through fmpy (which raises for anything worse than a warning)."""
        return status_of(self.fmu.terminate)

    def free(self):
        (self.fmu.fmi3FreeInstance if self.fmi3 else self.fmu.fmi2FreeInstance)(self.fmu.component)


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
        instance.free()
    a, b = (Instance(unzipdir, description, f"together{o}", start_values(spec, o)) for o in (1, 2))
    rows_a, rows_b = [], []
    for u_a, u_b in zip(input_sequence(spec, 1), input_sequence(spec, 2)):
        rows_a.append(a.step(u_a))
        rows_b.append(b.step(u_b))
    together = [digest(np.array(rows_a)), digest(np.array(rows_b))]
    for instance in (a, b):
        instance.fmu.terminate()
        instance.free()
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
    instance.free()
    return {"runs": runs}


def state(path, spec):
    """FMU state: get, step on, restore and step again; serialize into a fresh instance and step there."""
    unzipdir = extract(path)
    description = read_model_description(unzipdir)
    first = Instance(unzipdir, description, "saved", start_values(spec, 1))
    inputs = input_sequence(spec, 1)
    trajectory(first, inputs[:2])
    api = ("getFMUState", "setFMUState", "serializeFMUState", "deserializeFMUState", "freeFMUState") if first.fmi3 \
        else ("getFMUstate", "setFMUstate", "serializeFMUstate", "deSerializeFMUstate", "freeFMUstate")
    get, put, serialize, deserialize, free = (getattr(first.fmu, name) for name in api)
    saved, time = get(), first.time
    data = serialize(saved)
    ahead = digest(np.array(trajectory(first, inputs[2:])))
    put(saved)
    first.time = time
    again = digest(np.array(trajectory(first, inputs[2:])))
    free(saved)
    second = Instance(unzipdir, description, "restored", start_values(spec, 1))
    restored = deserialize(data)
    getattr(second.fmu, api[1])(restored)
    second.time = time
    elsewhere = digest(np.array(trajectory(second, inputs[2:])))
    for instance in (first, second):
        instance.fmu.terminate()
        instance.free()
    return {"ahead": ahead, "again": again, "elsewhere": elsewhere, "bytes": len(data)}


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
    statuses = {"initialize": status_of(refused.initialize), "terminate": refused.terminate_status()}
    refused.free()
    good = Instance(unzipdir, description, "after", start_values(spec, 1))
    statuses["after"] = digest(np.array(trajectory(good, input_sequence(spec, 1))))
    good.fmu.terminate()
    good.free()
    return statuses


def main(argv):
    command, path = argv[1], argv[2]
    if command == "repeat":
        report = repeat(path, int(argv[3]), json.loads(argv[4]))
    elif command == "series":
        result = simulate_fmu(path, stop_time=float(argv[3]), output_interval=float(argv[4]), step_size=float(argv[4]))
        report = {name: result[name].tolist() for name in result.dtype.names}
    elif command == "once":
        report = {"digest": simulate(path, json.loads(argv[3]), int(argv[4]))}
    else:
        report = {"pair": pair, "reset": reset, "bad": bad, "state": state}[command](path, json.loads(argv[3]))
    report["project_modules"] = sorted(m for m in sys.modules if m.split(".")[0] in ("system", "components")
                                       and not getattr(sys.modules[m], "__file__", "").count("/resources/"))
    print(json.dumps(report))


if __name__ == "__main__":
    main(sys.argv)
