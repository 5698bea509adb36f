"""The Python half of this project's FMI layer: what the FMU's binary (native/fmi2.c) calls.

One `Instance` per FMU instance runs a pythonfmu `Fmi2Slave` (a `BlockSlave` adapter) and owns what a
correct FMU must: the FMI state machine, the status of every call, and the log. The binary takes the GIL,
calls one method here and returns its status; no Python exception ever reaches it.

Error mapping, decided here and nowhere else (README, "Errors and FMI status"):

==========================================================================  =============================
what                                                                        status of that call
==========================================================================  =============================
a parameter or initial state refused (ConfigurationError, InconsistentState) fmi2Error
an input value refused (InputError), in the fmi2Set*/fmi2Get*/fmi2DoStep     fmi2Error
that found it
another ModelError in fmi2DoStep (singular configuration, integrator)        fmi2Discard
do_step returning False (any Fmi2Slave)                                      fmi2Discard
any other exception (a bug: the traceback is logged)                         fmi2Error
KeyboardInterrupt (Ctrl-C in a Python host), re-raised in its main thread    fmi2Error
a call the FMI 2 state machine does not allow in the current state           fmi2Error
==========================================================================  =============================

After fmi2Discard the slave reports fmi2Terminated and fmi2LastSuccessfulTime = the start of the step,
and its state is that of the step's start. After fmi2Error the instance takes fmi2Get*, fmi2Reset,
fmi2Terminate, fmi2SetFMUstate and fmi2FreeInstance; nothing else. fmi2Fatal is never returned by choice:
no error of one instance here corrupts another.
"""
import _thread
import importlib
import json
import sys
import traceback
from array import array
from pathlib import Path

OK, WARNING, DISCARD, ERROR, FATAL = range(5)
HAS_MESSAGES = 0x100
LABELS = ("OK", "Warning", "Discard", "Error", "Fatal")

# FMI 2 co-simulation states (FMI 2.0, section 4.2.4), and where each call is allowed.
INSTANTIATED, INITIALIZATION, STEP_COMPLETE, STEP_FAILED, TERMINATED, FAILED = (
    "instantiated", "initialization mode", "step complete", "step failed", "terminated", "error")
ANY = frozenset((INSTANTIATED, INITIALIZATION, STEP_COMPLETE, STEP_FAILED, TERMINATED, FAILED))
ALLOWED = {
    "fmi2SetupExperiment": {INSTANTIATED},
    "fmi2EnterInitializationMode": {INSTANTIATED},
    "fmi2ExitInitializationMode": {INITIALIZATION},
    "fmi2DoStep": {STEP_COMPLETE},
    "fmi2Terminate": {STEP_COMPLETE, STEP_FAILED, TERMINATED, FAILED},
    "fmi2Set": {INSTANTIATED, INITIALIZATION, STEP_COMPLETE},
}
# Where the state machine goes when a call fails.
ERROR_STATES = {DISCARD: STEP_FAILED, ERROR: FAILED}


def instantiate(resources, instance_name, guid, fmi_version, visible, logging_on, started_here):
    """Load the FMU's slave class from its resources and create one `Instance`: (Instance or None, messages).

    Never raises: what prevents loading (a missing dependency, a GUID or bundle mismatch) becomes a
    fmi2Fatal-level message naming it, and the binary then returns NULL from fmi2Instantiate.
    """
    try:
        manifest = json.loads((Path(resources) / "fmu.json").read_text())
        if started_here:
            _add_build_environment(Path(resources))
        if guid and guid != manifest["guid"]:
            raise LoadError(f"the host passed GUID {guid}, but these resources belong to {manifest['guid']}: "
                            f"modelDescription.xml and the binary come from different builds")
        slave_class = _load_class(manifest, Path(resources))
        instance = Instance(slave_class, instance_name, str(resources), bool(visible), bool(logging_on))
        return instance, instance.take_messages()
    except BaseException as exc:  # noqa: B902 - nothing may cross into the binary
        reason = str(exc) if isinstance(exc, (LoadError, ImportError)) else "".join(
            traceback.format_exception_only(type(exc), exc)).strip()
        text = f"{instance_name}: cannot instantiate the FMU from {resources}: {reason}"
        return None, ((FATAL, b"logStatusFatal", text.encode("utf-8", "replace")),)


class LoadError(Exception):
    """The FMU's resources cannot be loaded into this process (the message says why)."""


def _add_build_environment(resources):
    """A Python started by the binary (a C host) also searches the site folders of the build's Python."""
    import site
    for line in (resources / "python.txt").read_text().splitlines():
        if line.startswith("site="):
            site.addsitedir(line.partition("=")[2])   # with its .pth files (pin's cmeel prefix is one)


def _load_class(manifest, resources):
    """Import the slave class after checking that the process's `components` is the code it was built from."""
    from components.fmu import bundle
    bundle.require_bundle(manifest["digest"], manifest["name"])
    bundle.adopt(resources / "components")
    module_name, class_name = manifest["class"].split(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise LoadError(f"importing {module_name} failed ({exc}); the Python of this process needs the "
                        f"project's dependencies (pip install numpy scipy pin shapely pythonfmu)") from exc
    return getattr(module, class_name)


class Instance:
    """One FMU instance: the slave, the FMI state machine and the log (see the module docstring)."""

    def __init__(self, slave_class, instance_name, resources, visible, logging_on):
        self.slave_class, self.name, self.resources, self.visible = slave_class, instance_name, resources, visible
        self.logging_on, self.categories = logging_on, None
        self.messages = []
        self._new_slave()

    def _new_slave(self):
        self.slave = self.slave_class(instance_name=self.name, resources=self.resources, visible=self.visible)
        self.state, self.time, self.last_successful_time, self.terminated = INSTANTIATED, 0.0, 0.0, False

    # ------------------------------------------------------------------ log
    def take_messages(self):
        """Every waiting message as (status, category, text) bytes, filtered by the debug-logging setting."""
        self._collect()
        taken = tuple((status, category.encode(), text.encode("utf-8", "replace"))
                      for status, category, text in self.messages if self._wanted(status, category))
        self.messages.clear()
        return taken

    def _wanted(self, status, category):
        if status > OK:   # warnings and errors are always delivered
            return True
        return self.logging_on and (not self.categories or category in self.categories)

    def _collect(self):
        queue = getattr(self.slave, "log_queue", None)
        while queue:
            message = queue.pop(0)
            self.messages.append((int(message.status), message.category or "logAll", str(message.msg)))

    def _log(self, status, text):
        self.messages.append((status, f"logStatus{LABELS[status]}", text))

    def _status(self, status):
        if getattr(self.slave, "log_queue", None):
            self._collect()
        return status | HAS_MESSAGES if self.messages else status

    def _result(self, status, value=None):
        return self._status(status), value

    # ------------------------------------------------------------------ errors
    def _refuse(self, function):
        self._log(ERROR, f"{function} is not allowed in state '{self.state}' (FMI 2.0, section 4.2.4)")
        return ERROR

    def _failed(self, exc, function):
        """Map an exception to a status (module docstring), log it, move the state machine."""
        from components import errors
        if isinstance(exc, KeyboardInterrupt):
            self._log(ERROR, f"{function} interrupted (KeyboardInterrupt): the instance's state is undefined")
            _thread.interrupt_main()   # the host's main thread sees the Ctrl-C it asked for
            status = ERROR
        elif isinstance(exc, (errors.ConfigurationError, errors.InconsistentStateError, errors.InputError)):
            status = ERROR
            self._log(ERROR, self._describe(exc))
        elif isinstance(exc, errors.ModelError) and function == "fmi2DoStep":
            status = DISCARD
            self._log(ERROR, self._describe(exc))
        else:
            status = ERROR
            self._log(ERROR, f"{function} failed: internal error (a bug: please report it): "
                             f"{''.join(traceback.format_exception(type(exc), exc, exc.__traceback__)).strip()}")
        self.state = ERROR_STATES[status]
        return status

    def _describe(self, exc):
        during = f" at t = {self.time:.9g} s" if self.state in (STEP_COMPLETE, STEP_FAILED) else ""
        return f"{type(exc).__name__}{during}: {exc}"

    def _run(self, function, action):
        """Run `action()` (a call on the slave) if the state allows `function`; map what it raises."""
        if self.state not in ALLOWED.get(function, ANY):
            return self._status(self._refuse(function))
        try:
            action()
        except BaseException as exc:  # noqa: B902 - nothing may cross into the binary
            return self._status(self._failed(exc, function))
        return self._status(OK)

    # ------------------------------------------------------------------ life cycle
    def set_debug_logging(self, logging_on, categories):
        self.logging_on = bool(logging_on)
        self.categories = {c.decode() for c in categories if c is not None} or None
        return self._status(OK)

    def setup_experiment(self, tolerance_defined, tolerance, start, stop_defined, stop):
        def action():
            self.slave.setup_experiment(start, stop if stop_defined else None, tolerance if tolerance_defined else None)
            self.time = self.last_successful_time = start
        return self._run("fmi2SetupExperiment", action)

    def enter_initialization_mode(self):
        def action():
            self.slave.enter_initialization_mode()
            self.state = INITIALIZATION
        return self._run("fmi2EnterInitializationMode", action)

    def exit_initialization_mode(self):
        def action():
            self.slave.exit_initialization_mode()
            self.state = STEP_COMPLETE
        return self._run("fmi2ExitInitializationMode", action)

    def terminate(self):
        def action():
            if self.state != FAILED:   # a failed slave is not called again; terminating it is a no-op
                self.slave.terminate()
            self.state = TERMINATED
        return self._run("fmi2Terminate", action)

    def reset(self):
        """FMI 2 fmi2Reset: the instance as fmi2Instantiate left it (a new slave; the log settings stay)."""
        return self._run("fmi2Reset", self._new_slave)

    def unsupported(self, function):
        self._log(ERROR, f"{function} is not supported by this FMU (see its modelDescription.xml capabilities)")
        return self._status(ERROR)

    # ------------------------------------------------------------------ stepping
    def do_step(self, current_time, step_size, no_set_prior):
        if self.state not in ALLOWED["fmi2DoStep"]:
            return self._status(self._refuse("fmi2DoStep"))
        if not step_size > 0.0:
            self._log(ERROR, f"fmi2DoStep: communicationStepSize must be > 0, got {step_size!r}")
            return self._status(ERROR)
        self.time = current_time
        try:
            completed = self.slave.do_step(current_time, step_size)
        except BaseException as exc:  # noqa: B902
            status = self._failed(exc, "fmi2DoStep")
        else:
            status = OK if completed is not False else DISCARD
        if status == OK:
            self.time = self.last_successful_time = current_time + step_size
        else:
            self.last_successful_time, self.terminated = current_time, True
            if status == DISCARD:
                self.state = STEP_FAILED
        return self._status(status)

    def get_status(self, kind, kind_type):
        """fmi2Get*Status: kind 2 LastSuccessfulTime (real), 3 Terminated (boolean); no asynchronous steps."""
        known = {(2, "real"): self.last_successful_time, (3, "boolean"): int(self.terminated),
                 (0, "status"): OK}
        if (kind, kind_type) not in known:
            self._log(WARNING, f"fmi2Get{kind_type.capitalize()}Status: status kind {kind} is not provided "
                               f"(this FMU does not step asynchronously)")
            return self._result(DISCARD)
        return self._result(OK, known[kind, kind_type])

    # ------------------------------------------------------------------ values
    # The hot path of every master: one call, no closure, the values copied in and out in one go.
    def get_real(self, references, values):
        return self._get("fmi2GetReal", self.slave.get_real, references, values, "d")

    def get_integer(self, references, values):
        return self._get("fmi2GetInteger", self.slave.get_integer, references, values, "i")

    def get_boolean(self, references, values):
        return self._get("fmi2GetBoolean", self.slave.get_boolean, references, values, "i")

    def set_real(self, references, values):
        return self._set("fmi2SetReal", self.slave.set_real, references, values.cast("d").tolist())

    def set_integer(self, references, values):
        return self._set("fmi2SetInteger", self.slave.set_integer, references, values.cast("i").tolist())

    def set_boolean(self, references, values):
        return self._set("fmi2SetBoolean", self.slave.set_boolean, references,
                         [bool(v) for v in values.cast("i")])

    def set_string(self, references, strings):
        if any(s is None for s in strings):
            self._log(ERROR, "fmi2SetString: a value is a NULL pointer")
            return self._status(ERROR)
        return self._set("fmi2SetString", self.slave.set_string, references,
                         [s.decode("utf-8") for s in strings])

    def get_string(self, references):
        try:
            found = tuple(s.encode("utf-8") for s in self.slave.get_string(references.cast("I").tolist()))
        except BaseException as exc:  # noqa: B902 - nothing may cross into the binary
            return self._status(self._failed(exc, "fmi2GetString")), ()
        return self._status(OK), found

    def _get(self, function, getter, references, out, code):
        try:
            found = getter(references.cast("I").tolist())
            out.cast(code)[:] = array(code, found)
        except BaseException as exc:  # noqa: B902
            return self._status(self._failed(exc, function))
        return self._status(OK)

    def _set(self, function, setter, references, values):
        if self.state not in ALLOWED["fmi2Set"]:
            return self._status(self._refuse(function))
        try:
            setter(references.cast("I").tolist(), values)
        except BaseException as exc:  # noqa: B902
            return self._status(self._failed(exc, function))
        return self._status(OK)

    # ------------------------------------------------------------------ FMU state
    def get_state(self):
        snapshot = []

        def action():
            snapshot.append({"fmi": [self.state, self.time, self.last_successful_time, self.terminated],
                             "slave": self.slave._get_fmu_state()})
        status = self._run("fmi2GetFMUstate", action)
        return status, (snapshot[0] if snapshot else None)

    def set_state(self, state):
        def action():
            self.slave._set_fmu_state(state["slave"])
            self.state, self.time, self.last_successful_time, self.terminated = state["fmi"]
        return self._run("fmi2SetFMUstate", action)

    def serialize(self, state):
        found = []
        status = self._run("fmi2SerializeFMUstate", lambda: found.append(json.dumps(state).encode()))
        return status, (found[0] if found else None)

    def deserialize(self, data):
        found = []
        status = self._run("fmi2DeSerializeFMUstate", lambda: found.append(json.loads(data.decode())))
        return status, (found[0] if found else None)
