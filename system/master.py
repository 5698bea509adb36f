"""The co-simulation master's state machine, shared by every algorithm.

`Master.step()` owns the state machine (instantiated -> initialized ->
stepping -> finished/failed); an algorithm only implements `_step_impl(k)`,
which advances every instance due at step k from t_k = t0 + k*h to t_{k+1}.
Time is always t0 + k*h from the integer k, never accumulated.

Communication point update (`_propagate`): after the doSteps, instances are
visited in topological order of the *feedthrough* graph (an edge a -> b for
each connection into an input on which some output of b depends, from
`ModelStructure/Outputs`). Each sets those inputs, then its outputs are read,
so a direct-feedthrough block (e.g. a controller whose output depends on its
input) adds no step of delay. Inputs no output depends on are set just before
the instance's next fmi2DoStep.
"""
from fmpy.fmi2 import fmi2Terminated

from system import graph
from system.errors import FmuFault
from system.multirate import Schedule
from system.values import typed_value

OK, WARNING, DISCARD, ERROR, FATAL = range(5)


class CallFailed(Exception):
    """Raised inside the hot loop; `Master` turns it into an `FmuFault` with the time."""

    def __init__(self, instance, call, status):
        super().__init__(instance, call, status)
        self.instance, self.call, self.status = instance, call, status


def set_inputs(inst, batches):
    """Gather each batch's values from the store and hand them to one fmi2SetXxx."""
    for pairs, source, ct_values, store, index, values, function, component, vr, n, call in batches:
        if pairs is None:
            store.take(index, out=values)
        else:
            for destination, slot in pairs:
                ct_values[destination] = source[slot]
        status = function(component, vr, n, ct_values)
        if status > WARNING:
            raise CallFailed(inst, call, status)


def get_outputs(inst):
    """One fmi2GetXxx per type, written straight into the stores."""
    for function, component, vr, n, values, call in inst.gets:
        status = function(component, vr, n, values)
        if status > WARNING:
            raise CallFailed(inst, call, status)


class Master:
    """Base of every algorithm: initialization, communication, fault handling, recording.

    Parameters
    ----------
    description : SystemDescription
    models : dict
        Model descriptions by instance name (already checked).
    wiring : Wiring
        Instances (instantiated, not initialized), stores and record columns.
    recorder : Recorder
        Receives one row per communication point.
    """

    def __init__(self, description, models, wiring, recorder):
        self.description, self.models, self.wiring, self.recorder = description, models, wiring, recorder
        self.instances = list(wiring.instances.values())
        self.t0 = description.defaultExperiment.startTime
        self.h = description.baseStepSize
        self.k = 0
        self.state = "instantiated"
        names = [i.name for i in self.instances]
        self.propagation = self._ordered(graph.instance_order(names, self._edges(initial=False)))
        self.init_order = self._ordered(graph.instance_order(names, self._edges(initial=True)))
        self.schedule = Schedule(self.instances, self.propagation, self.stepping_order())
        for inst in self.instances:
            inst.step_size = inst.stepMultiple * self.h

    def _edges(self, initial):
        """Instance edges a -> b for unbroken connections into b's feedthrough inputs."""
        edges, broken = {}, set(self.description.loopBreaks)
        if not initial and self.description.feedthrough == "sampled":
            return edges
        # Once per instance, not per connection: a 100-connection system (tracking3d) spent 0.1 s here per run.
        feedthrough = {name: graph.feedthrough_inputs(md, initial) for name, md in self.models.items()}
        for c in self.description.connections:
            if c not in broken and c.endConnector in feedthrough[c.endElement]:
                edges.setdefault(c.startElement, set()).add(c.endElement)
        return edges

    def _ordered(self, names):
        return [self.wiring.instances[n] for n in names]

    def stepping_order(self):
        """Order in which instances call fmi2DoStep within a step (irrelevant for Jacobi)."""
        return self.instances

    def time(self, k):
        """Communication point t_k = t0 + k*h."""
        return self.t0 + k * self.h

    def initialize(self, stop_time):
        """FMI 2 initialization: setup, start values, init mode, propagation, exit, first row."""
        assert self.state == "instantiated", self.state
        self.state = "initializing"
        for inst in self.instances:
            self._call(inst, "fmi2SetupExperiment", inst.slave.setupExperiment, None, self.t0, stop_time)
            self._bind_parameters(inst)
        for inst in self.instances:
            self._call(inst, "fmi2EnterInitializationMode", inst.slave.enterInitializationMode)
        self._guarded(self._initial_propagation)
        for inst in self.instances:
            self._call(inst, "fmi2ExitInitializationMode", inst.slave.exitInitializationMode)
            inst.initialized = True
        self._guarded(self._propagate, self.propagation)
        self.state = "initialized"
        self.recorder.record(0, self.time(0), self.wiring)

    def _initial_propagation(self):
        """Outputs to inputs in InitialUnknowns dependency order, then the remaining inputs."""
        for inst in self.init_order:
            set_inputs(inst, inst.init_ft)
            get_outputs(inst)
        for inst in self.instances:
            set_inputs(inst, inst.init_other)

    def _bind_parameters(self, inst):
        """Set the description's parameter bindings with the setter of each variable's type."""
        component = self.description.component(inst.name)
        variables = {v.name: v for v in self.models[inst.name].modelVariables}
        for name, value in component.parameterBindings.items():
            v = variables[name]
            kind = "Integer" if v.type == "Enumeration" else v.type
            setter = {"Real": inst.slave.setReal, "Integer": inst.slave.setInteger,
                      "Boolean": inst.slave.setBoolean, "String": inst.slave.setString}[kind]
            self._call(inst, f"fmi2Set{kind}", setter, [v.valueReference], [typed_value(v.type, value)])

    def _propagate(self, order):
        """Communication point update (module docstring): feedthrough inputs, then outputs."""
        for inst in order:
            set_inputs(inst, inst.sets_ft)
            get_outputs(inst)

    def step(self):
        """Advance one base step; record the new communication point. Returns t_{k+1}."""
        assert self.state in ("initialized", "stepping"), self.state
        self.state = "stepping"
        k = self.k
        self._guarded(self._step_impl, k)
        self.k = k + 1
        t = self.t0 + self.k * self.h
        self.recorder.record(self.k, t, self.wiring)
        return t

    def _step_impl(self, k):
        raise NotImplementedError

    def _guarded(self, function, *args):
        """Run `function`; an FMI failure becomes an `FmuFault` at the current communication point."""
        try:
            function(*args)
        except CallFailed as failed:
            raise self._fault(failed.instance, failed.call, failed.status) from None

    def _call(self, inst, call, function, *args):
        """A high-level fmpy call whose FMICallException becomes an `FmuFault`."""
        try:
            return function(*args)
        except Exception as err:
            raise self._fault(inst, call, getattr(err, "status", ERROR), str(err)) from None

    def _fault(self, inst, call, status, detail=None):
        """Mark the instance, ask fmi2Terminated after a discard, build the `FmuFault`."""
        inst.status = status
        self.state = "failed"
        terminated = None
        if status == DISCARD:
            try:
                terminated = inst.slave.getBooleanStatus(fmi2Terminated)
            except Exception:  # fmi2GetBooleanStatus is optional; many FMUs refuse it
                terminated = None
        log = list(inst.log.lines) + ([detail] if detail and not inst.log.lines else [])
        return FmuFault(inst.name, call, self.time(self.k), status, log, terminated)

    def terminate(self):
        """fmi2Terminate every instance that FMI 2 allows to: initialized, and not after error or fatal.

        An instance still in initialization mode (a fault there) is only freed: FMI 2 has no
        fmi2Terminate from that state.
        """
        if self.state not in ("initialized", "stepping", "failed"):
            return
        for inst in self.instances:
            if inst.status < ERROR and inst.initialized:
                try:
                    inst.slave.terminate()
                except Exception:  # terminating is best effort once a run has failed
                    pass
        self.state = "terminated"

