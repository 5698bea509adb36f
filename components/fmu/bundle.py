"""Guard for the one interpreter that all pythonfmu FMUs of a process share.

Every FMU of this project bundles the whole `components` package under that
same name, and Python imports a module once per process: the second FMU
loaded uses the first one's copy. That is harmless exactly when both copies
are the same code, so each FMU's entry script calls `require_bundle` with the
digest of the sources it was built from, and refuses to load (naming both
copies) when the `components` already imported differs.
"""
import hashlib
from pathlib import Path

import components


def source_digest(package_dir):
    """SHA-256 of every .py file under `package_dir` (relative path and bytes, sorted)."""
    root = Path(package_dir)
    digest = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*.py") if "__pycache__" not in p.parts):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()


_LOADED = {}   # digest of the imported `components`, computed once: it is the code this process runs


def require_bundle(expected, fmu_name):
    """Raise ImportError unless the imported `components` has the sources `fmu_name` was built from.

    pythonfmu runs the entry script at every instantiation; the imported package's digest is computed
    at the first one only, since that is the code the process keeps running even if the files change.
    """
    loaded_dir = Path(components.__file__).parent
    if loaded_dir not in _LOADED:
        _LOADED[loaded_dir] = source_digest(loaded_dir)
    found = _LOADED[loaded_dir]
    if found != expected:
        raise ImportError(
            f"FMU {fmu_name} was built from components {expected[:12]}, but this process already imported "
            f"components {found[:12]} from {loaded_dir}: FMUs from different builds cannot share one Python "
            f"process. Rebuild them all from one source tree (python build.py).")


def adopt(bundle_dir):
    """Let the imported `components` also find modules in this FMU's copy, `bundle_dir`.

    The first FMU loaded into a process provides `components`; a host may delete its extraction folder
    afterwards (fmpy.simulate_fmu does), and a module not imported yet (another FMU's model) could then no
    longer be found. Each imported package of `components` therefore searches every FMU's copy too: after
    `require_bundle`, they are the same code.
    """
    import sys
    root = Path(bundle_dir)
    for name, module in list(sys.modules.items()):
        path = getattr(module, "__path__", None)
        if name.split(".")[0] != "components" or path is None:
            continue
        folder = root.joinpath(*name.split(".")[1:])
        if folder.is_dir() and str(folder) not in path:
            path.append(str(folder))
