"""FMUs on fmpy's low-level FMI 2 API: extraction cache, library pool, per-instance logging.

A `Session` keeps what is expensive across runs: each FMU file is extracted
once (keyed by path, mtime and size) and its model description read once; a
freed instance returns its `FMU2Slave` (with the shared library still loaded)
to a pool, so the next run only calls fmi2Instantiate. A campaign running many
co-simulations in one worker process keeps one `Session`.
"""
import atexit
import ctypes
import importlib
import logging
import shutil
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy import calloc, free
from fmpy.logging import addLoggerProxy

from system.archives import check_archive

LABELS = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")
LEVELS = (logging.INFO, logging.WARNING, logging.WARNING, logging.ERROR, logging.CRITICAL, logging.INFO)
LOG_KEEP = 200  # log lines kept per instance for a fault message


@dataclass
class Unpacked:
    """One extracted FMU: its folder, its model description and idle slaves of it."""

    path: Path
    directory: str
    modelDescription: object
    idle: list = field(default_factory=list)


class InstanceLog:
    """The FMI logger callback of one instance: forwards to `logging`, keeps recent lines.

    The logger is named `system.fmu.<instance>`. fmpy's native proxy
    (`addLoggerProxy`) formats the printf-style message before it reaches us,
    exactly as fmpy's own `printLogMessage` receives it.
    """

    def __init__(self, instance):
        self.instance = instance
        self.lines = []
        self.logger = logging.getLogger(f"system.fmu.{instance}")
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(self._receive)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(ctypes.byref(self.callbacks))

    def _receive(self, component, instance_name, status, category, message):
        label = LABELS[status] if 0 <= status < len(LABELS) else str(status)
        text = f"[{label}] {message.decode('utf-8', 'replace')}"
        self.lines.append(text)
        del self.lines[:-LOG_KEEP]
        self.logger.log(LEVELS[status] if 0 <= status < len(LEVELS) else logging.ERROR, text)


class Session:
    """Extracted FMUs and loaded libraries, reusable across runs (see module docstring).

    A run frees its instances (fmi2FreeInstance) and keeps their libraries
    loaded; the next run re-instantiates. fmi2Reset is not used: not every
    FMU supports it well, and free + instantiate measured as fast (see
    benchmarks/master.py).
    """

    def __init__(self):
        self._root = Path(tempfile.mkdtemp(prefix="system-fmus-"))
        self._unpacked = {}
        self._abandoned = []
        atexit.register(shutil.rmtree, self._root, True)  # also when close() is never called

    def unpack(self, path):
        """The `Unpacked` FMU at `path`, extracted on first use or when the file changed."""
        path = Path(path).resolve()
        stat = path.stat()
        key = (str(path), stat.st_mtime_ns, stat.st_size)
        if key not in self._unpacked:
            check_archive(path)   # an entry leaving the folder is refused by name (zipfile would rename it)
            directory = extract(str(path), unzipdir=str(self._root / f"{len(self._unpacked)}_{path.stem}"))
            self._unpacked[key] = Unpacked(path, directory, read_model_description(directory))
        return self._unpacked[key]

    def model_description(self, path):
        """The model description of the FMU at `path` (read once per file version)."""
        return self.unpack(path).modelDescription

    def instantiate(self, path, instance):
        """Instantiate `path` as `instance`; returns (FMU2Slave, InstanceLog)."""
        unpacked = self.unpack(path)
        md = unpacked.modelDescription
        if md.coSimulation is None:
            raise ValueError(f"{instance}: {path.name} does not support FMI 2 co-simulation")
        slave = unpacked.idle.pop() if unpacked.idle else FMU2Slave(
            guid=md.guid, unzipDirectory=unpacked.directory,
            modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance)
        slave.instanceName = instance
        keep_entry_module(unpacked.directory)
        _guard_library_teardown(slave)
        log = InstanceLog(instance)
        slave.instantiate(callbacks=log.callbacks, loggingOn=True)
        slave.unpacked = unpacked
        return slave, log

    def release(self, slave, fatal=False):
        """Free the instance but keep the library loaded for the next run.

        After fmi2Fatal FMI 2 allows no further call on any instance of the
        FMU, so a fatal instance is neither freed nor reused; it is kept (with
        its logger callback, which the FMU may still call) until exit.
        """
        if fatal:
            self._abandoned.append(slave)
            return
        try:
            slave.fmi2FreeInstance(slave.component)
        finally:
            slave.component = None
            slave.unpacked.idle.append(slave)

    def close(self):
        """Forget the pooled slaves and delete the extracted files.

        The shared libraries are not unloaded: a pythonfmu FMU leaves objects
        in the process's interpreter whose code lives in its library, and
        unloading it makes the next garbage collection crash.
        """
        for unpacked in self._unpacked.values():
            unpacked.idle.clear()
        self._unpacked.clear()
        shutil.rmtree(self._root, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def keep_entry_module(directory):
    """Work around pythonfmu 0.7.0 over-releasing its entry module's namespace.

    Its export library's `findClass`, run by every fmi2Instantiate, calls
    Py_DECREF on the borrowed result of PyModule_GetDict. Without a
    compensating reference the second instantiation of a pythonfmu FMU in a
    process fails or crashes (measured on fmus/DualArmPlant.fmu: the namespace
    refcount is 1 after the first fmi2Instantiate). So: import the entry
    module the way pythonfmu does (resources appended to sys.path) and add one
    raw reference before each instantiation, which that call consumes. Not a
    Python-level reference: releasing it at exit would free the namespace
    under the module. FMUs without resources/slavemodule.txt are untouched.
    """
    marker = Path(directory) / "resources" / "slavemodule.txt"
    if not marker.is_file():
        return
    name = marker.read_text().strip()
    if name not in sys.modules:
        resources = str(marker.parent)
        sys.path.append(resources)
        try:
            importlib.import_module(name)
        finally:
            sys.path.remove(resources)
    ctypes.pythonapi.Py_IncRef(ctypes.py_object(sys.modules[name].__dict__))


_guarded_libraries = set()


def _guard_library_teardown(slave):
    """Work around pythonfmu 0.7.0's use-after-free when the process exits with its library loaded.

    Its library keeps a static `std::shared_ptr<PyState>` and also resets it
    from a `__attribute__((destructor))` function, which runs after the C++
    static destructors have freed the PyState: valgrind shows an invalid read
    in `finalizePythonInterpreter` of a block freed by the exit handlers, and
    the heap corruption it causes aborts the process at exit ("corrupted
    double-linked list", seen in about 1 run in 15, and every time for some
    heap layouts). Calling the library's exported `finalizePythonInterpreter`
    from a Python atexit handler, while everything is alive, empties the
    shared pointer first, so both later resets are no-ops. It only drops the
    global reference: live instances keep theirs.
    """
    library = getattr(slave, "dll", None)
    teardown = getattr(library, "finalizePythonInterpreter", None) if library is not None else None
    if teardown is None or id(library) in _guarded_libraries:
        return
    _guarded_libraries.add(id(library))
    teardown.restype = None
    atexit.register(teardown)


_default = None


def default_session():
    """The process-wide session used when the caller passes none."""
    global _default
    if _default is None:
        _default = Session()
    return _default
