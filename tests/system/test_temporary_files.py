"""Temporary folders (extracted FMUs and SSPs, Dask's scratch space) are gone when the command ends."""
import subprocess
import sys

import pytest

LOOP = """connections = ["integrator.x -> gain.u", "gain.y -> integrator.u"]
[experiment]
stop_time = 0.5
step = 0.1
[instances.integrator]
fmu = "{integrator}"
[instances.gain]
fmu = "{gain}"
"""


@pytest.mark.parametrize("command", [
    ["run", "loop.ssp", "--out", "out"],
    ["describe", "loop.ssp"],
    ["campaign", "loop.toml", "--runs", "2", "--workers", "1", "--vary", "gain.k=uniform(-2, -1)", "--out", "c"],
    ["run", "loop.toml", "--set", "gain.k=bad"],       # refused: the FMUs were extracted for the checks
], ids=["run-ssp", "describe-ssp", "dask-campaign", "refused"])
def test_nothing_is_left_in_the_temporary_folder(fmus, tmp_path, command):
    (tmp_path / "loop.toml").write_text(LOOP.replace("{integrator}", str(fmus["integrator"]))
                                        .replace("{gain}", str(fmus["gain"])))
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    env = {"TMPDIR": str(temporary), "PATH": "/usr/bin:/bin"}
    export = subprocess.run([sys.executable, "-m", "system", "export", "loop.toml", "--ssp", "loop.ssp"],
                            cwd=tmp_path, capture_output=True, text=True, env=env, timeout=120)
    assert export.returncode == 0, export.stderr
    done = subprocess.run([sys.executable, "-m", "system", *command], cwd=tmp_path, capture_output=True, text=True,
                          env=env, timeout=300)
    assert done.returncode in (0, 2), done.stderr
    assert sorted(p.name for p in temporary.iterdir()) == []
