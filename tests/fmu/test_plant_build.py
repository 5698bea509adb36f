"""The build: every FMU that build.py produces validates, and two builds differ only in GUID and date."""
import re
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu


VOLATILE = re.compile(rb'\s(guid|generationDateAndTime)="[^"]*"')
MANIFEST_GUID = re.compile(rb'"guid": "[^"]*"')   # resources/fmu.json repeats the GUID for the binary's check


@pytest.fixture(scope="module")
def two_builds(tmp_path_factory, build_fmus):
    """Two complete builds (every FMU of components/fmu) into two fresh folders."""
    folders = [tmp_path_factory.mktemp(f"build{i}") for i in (1, 2)]
    for folder in folders:
        build_fmus(folder)
    return folders


def test_every_fmu_in_the_build_passes_validation(two_builds):
    fmus = sorted(two_builds[0].glob("*.fmu"))
    assert "DualArmPlant.fmu" in [f.name for f in fmus]
    problems = {f.name: validate_fmu(str(f)) for f in fmus}
    assert problems == {f.name: [] for f in fmus}


def test_two_builds_differ_only_in_guid_and_generation_date(two_builds):
    first, second = (sorted(f.name for f in folder.glob("*.fmu")) for folder in two_builds)
    assert first == second
    for name in first:
        with zipfile.ZipFile(two_builds[0] / name) as a, zipfile.ZipFile(two_builds[1] / name) as b:
            assert a.namelist() == b.namelist(), name
            for member in a.namelist():
                x, y = a.read(member), b.read(member)
                if member == "modelDescription.xml":
                    assert x != y, f"{name}: the GUID should be fresh in every build"
                    x, y = VOLATILE.sub(b"", x), VOLATILE.sub(b"", y)
                if member == "resources/fmu.json":
                    x, y = MANIFEST_GUID.sub(b"", x), MANIFEST_GUID.sub(b"", y)
                assert x == y, f"{name}: {member} differs between two builds"


def test_plant_model_description_is_complete(plant_fmu):
    """Units on every dimensional Real, a description on every variable, a DefaultExperiment (issue 2, item 5)."""
    description = read_model_description(str(plant_fmu))
    assert description.defaultExperiment is not None and float(description.defaultExperiment.stepSize) == 0.01
    dimensionless = {"integrator.rtol", "integrator.atol"}
    for v in description.modelVariables:
        assert v.description, v.name
        if v.type == "Real" and v.name not in dimensionless:
            assert v.unit, f"{v.name} has no unit"
    structure = description.outputs
    assert structure and all(not u.dependencies for u in structure), "plant outputs have no direct feedthrough"
