"""Session fixtures shared by every FMU test: build the project's FMUs once, open instances safely.

    def test_something(built_fmu, open_fmu):
        path = built_fmu("DualArmPlant")           # built once per test run by `python build.py`
    # build_fmus(folder) builds every FMU into another folder (e.g. to compare two builds)
        plant = open_fmu(path, parameters={...})   # a system.harness.FmuHarness, closed after the test

`built_fmu(name)` runs ``python build.py --dest <session tmp dir> NAME`` the
first time a name is asked for, and returns the path of ``NAME.fmu``.

`open_fmu` exists because of a reference-counting bug in the pythonfmu 0.7.0
export library: its `findClass` (run by every fmi2Instantiate) calls
``Py_DECREF`` on the borrowed ``PyModule_GetDict`` of the FMU's entry module.
The first instance of an FMU in a process works; the decrement frees the entry
module's namespace, and the second fmi2Instantiate of the same FMU fails with
``[ctor] findClass AttributeError("module has no attribute 'DualArmPlant'")``
(and the process may segfault at exit). A test process opens many instances,
so `open_fmu` imports the entry module once and adds one reference to its
namespace before every instantiation, which that call then consumes. The
reference must be a raw ``Py_IncRef`` that is never given back: a Python-level
reference (an entry in a list) would be released at the end of the session
and free the namespace under the module, which crashes the garbage collector.
"""
import ctypes
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import components  # (import the tree's package first, never an FMU's bundled copy)
from components.fmu.bundle import source_digest
from system.harness import FmuHarness

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """The folder the session's FMUs are built into (empty until `built_fmu` is used)."""
    return tmp_path_factory.mktemp("fmus")


def _build(dest, names=()):
    """Run build.py into `dest` for `names` (all FMUs when empty); return its stdout. Fails the test on error."""
    result = subprocess.run([sys.executable, str(ROOT / "build.py"), "--dest", str(dest), *names],
                            cwd=ROOT, capture_output=True, text=True, timeout=600)
    if result.returncode != 0:
        pytest.fail(f"build.py {' '.join(names)} failed ({result.returncode}):\n{result.stdout}\n{result.stderr}")
    return result.stdout


@pytest.fixture(scope="session")
def build_fmus():
    """build_fmus(dest, names=()) -> build.py's output: build `names` (default: every FMU) into `dest`."""
    return _build


@pytest.fixture(scope="session")
def built_fmu(fmu_dir):
    """built_fmu(name) -> Path of `name`.fmu, built by build.py at most once per test run."""
    paths = {}

    def get(name):
        if name not in paths:
            _build(fmu_dir, [name])
            paths[name] = fmu_dir / f"{name}.fmu"
        return paths[name]
    return get


class _EntryModuleKeeper:
    """Adds one reference to an FMU entry module's namespace per instantiation (see module docstring)."""

    def __init__(self, folder):
        self.folder = Path(folder)

    def before_instantiate(self, fmu_path):
        with zipfile.ZipFile(fmu_path) as archive:
            module_name = archive.read("resources/slavemodule.txt").decode().strip()
            entry = archive.read(f"resources/{module_name}.py").decode()
        _require_same_sources(fmu_path, entry)
        if module_name not in sys.modules:
            resources = self.folder / module_name
            with zipfile.ZipFile(fmu_path) as archive:
                archive.extractall(resources)
            sys.path.insert(0, str(resources / "resources"))
            try:
                __import__(module_name)
            finally:
                sys.path.remove(str(resources / "resources"))
        ctypes.pythonapi.Py_IncRef(ctypes.py_object(sys.modules[module_name].__dict__))


def _require_same_sources(fmu_path, entry_script):
    """Fail clearly when components/ changed since the FMU was built.

    The entry script checks the digest of the imported `components` at every
    fmi2Instantiate (components/fmu/bundle.py); when someone edits the tree
    during a test run, instantiation fails with an opaque pythonfmu message.
    """
    built = re.search(r'require_bundle\("([0-9a-f]{64})"', entry_script)
    now = source_digest(Path(components.__file__).parent)
    if built and built.group(1) != now:
        pytest.fail(f"{Path(fmu_path).name} was built from components {built.group(1)[:12]}, but components/ now "
                    f"has {now[:12]}: the tree changed during the test run; rerun")


@pytest.fixture(scope="session")
def _entry_modules(tmp_path_factory):
    return _EntryModuleKeeper(tmp_path_factory.mktemp("entry_modules"))


@pytest.fixture
def open_fmu(_entry_modules):
    """open_fmu(path, **FmuHarness kwargs) -> FmuHarness; every instance is closed after the test.

    If instantiation or initialization fails, `FmuCallError` propagates; the
    instance is closed after the test, or abandoned if it returned fmi2Fatal.
    """
    opened = []

    def open_one(path, **kwargs):
        _entry_modules.before_instantiate(path)
        initialize = kwargs.pop("initialize", True)
        harness = FmuHarness(path, initialize=False, **kwargs)
        opened.append(harness)
        if initialize:
            harness.initialize()
        return harness
    yield open_one
    for harness in opened:
        if any(status == "fatal" for status, _ in harness.log):
            _abandon(harness)
        harness.close()


_ABANDONED = []   # instances after fmi2Fatal: kept alive, never terminated nor freed (see `_abandon`)


def _abandon(harness):
    """Drop an instance that returned fmi2Fatal without any further FMI call.

    FMI 2.0 allows no call after fmi2Fatal, and pythonfmu 0.7.0 enforces it the
    hard way: on a Python exception its `handle_py_exception` releases the
    instance's Python objects (`cleanPyObject`) without clearing the pointers,
    so fmi2Terminate calls into a freed object and fmi2FreeInstance releases
    the slave class a second time; either crashes the process at a later FMI
    call of any instance. The instance is leaked instead (a few kB).
    """
    _ABANDONED.append(harness.fmu)
    harness.fmu = None
