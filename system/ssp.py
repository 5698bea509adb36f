"""SSP 1.0: read a SystemStructure.ssd (or an .ssp archive) and export a system as .ssp.

The export is what libcosim (libcosimpy 0.0.6, `CosimExecution.from_ssp_file`)
loads unchanged: `SystemStructure.ssd` at the archive root, the FMUs under
`resources/`, every component's connectors typed (`ssc:Real` ...), parameter
values as an inline `ssd:ParameterBinding` / `ssv:ParameterSet`, the base step
as `osp:FixedStepAlgorithm baseStepSize` and a step multiple as
`osp:StepSizeHint`. What only our master uses (algorithm, Gauss-Seidel order,
loop breaks, recorded variables) sits in a `ssd:Annotation` of type
`org.dualarm.system` on the system, which other tools ignore.
"""
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from system.description import Component, Connection, DefaultExperiment, SystemDescription
from system.errors import DescriptionError

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
      "dasys": "https://github.com/dualarm-fmi/system"}
OUR_ANNOTATION = "org.dualarm.system"
OSP_ANNOTATION = "com.opensimulationplatform"
TYPES = ("Real", "Integer", "Boolean", "String")
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)


def q(tag):
    """Clark notation of a prefixed tag, e.g. q("ssd:System")."""
    prefix, name = tag.split(":")
    return f"{{{NS[prefix]}}}{name}"


def read_ssp(path):
    """Extract an .ssp archive (once per file version) and read its SystemStructure.ssd."""
    path = Path(path).resolve()
    stat = path.stat()
    target = Path(tempfile.gettempdir()) / f"system-ssp-{path.stem}-{stat.st_mtime_ns}-{stat.st_size}"
    if not (target / "SystemStructure.ssd").is_file():
        try:
            with zipfile.ZipFile(path) as archive:
                archive.extractall(target)
        except zipfile.BadZipFile as err:
            raise DescriptionError(f"{path}: not an SSP archive ({err})") from None
    if not (target / "SystemStructure.ssd").is_file():
        raise DescriptionError(f"{path}: no SystemStructure.ssd at the archive root")
    return read_ssd(target / "SystemStructure.ssd", name=path.stem)


def read_ssd(path, name=None):
    """Read a SystemStructure.ssd into a `SystemDescription` (sources relative to its folder)."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as err:
        raise DescriptionError(f"{path}: {err}") from None
    system = root.find(q("ssd:System"))
    if root.tag != q("ssd:SystemStructureDescription") or system is None:
        raise DescriptionError(f"{path}: not an SSP 1.0 SystemStructureDescription")
    description = SystemDescription(name=name or root.get("name", path.stem), baseDirectory=path.resolve().parent)
    description.scenario = description.name
    experiment = root.find(q("ssd:DefaultExperiment"))
    base = _base_step(experiment)
    if base is not None:
        description.baseStepSize = base
    if experiment is not None:
        description.defaultExperiment = DefaultExperiment(float(experiment.get("startTime", 0.0)),
                                                          float(experiment.get("stopTime", 1.0)))
    for element in system.iterfind("ssd:Elements/ssd:Component", NS):
        description.elements.append(_read_component(path, element, description.baseStepSize))
    for c in system.iterfind("ssd:Connections/ssd:Connection", NS):
        description.connections.append(Connection(c.get("startElement"), c.get("startConnector"),
                                                  c.get("endElement"), c.get("endConnector")))
    _read_our_annotation(system, description)
    return description


def _base_step(experiment):
    if experiment is None:
        return None
    algorithm = experiment.find(".//osp:FixedStepAlgorithm", NS)
    return float(algorithm.get("baseStepSize")) if algorithm is not None else None


def _read_component(path, element, base_step):
    """An `ssd:Component` with its parameter bindings (inline or from an .ssv file)."""
    component = Component(element.get("name"), element.get("source"))
    for binding in element.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        if binding.get("source"):
            parameter_set = ET.parse(path.parent / binding.get("source")).getroot()
        else:
            parameter_set = binding.find("ssd:ParameterValues/ssv:ParameterSet", NS)
        prefix = binding.get("prefix", "")
        for parameter in parameter_set.iterfind("ssv:Parameters/ssv:Parameter", NS):
            name = parameter.get("name")
            name = name[len(prefix):] if prefix and name.startswith(prefix) else name
            component.parameterBindings[name] = _parameter_value(path, component.name, parameter)
    hint = element.find(".//osp:StepSizeHint", NS)
    if hint is not None:
        component.stepMultiple = max(1, round(float(hint.get("value")) / base_step))
    return component


def _parameter_value(path, instance, parameter):
    for typ, cast in (("Real", float), ("Integer", int), ("String", str)):
        node = parameter.find(f"ssv:{typ}", NS)
        if node is not None:
            return cast(node.get("value"))
    node = parameter.find("ssv:Boolean", NS)
    if node is not None:
        return node.get("value").strip().lower() in ("true", "1")
    raise DescriptionError(f"{path}: parameter {instance}.{parameter.get('name')} has no supported type")


def _read_our_annotation(system, description):
    """Algorithm, order, loop breaks and record patterns, if this file was written by us."""
    for annotation in system.iterfind("ssd:Annotations/ssc:Annotation", NS):
        if annotation.get("type") != OUR_ANNOTATION:
            continue
        master = annotation.find("dasys:Master", NS)
        if master is not None:
            description.algorithm = master.get("algorithm", description.algorithm)
            description.feedthrough = master.get("feedthrough", description.feedthrough)
            if master.get("order"):
                description.executionOrder = master.get("order").split()
        description.loopBreaks = [Connection.parse(e.get("connection"))
                                  for e in annotation.iterfind("dasys:BreakLoop", NS)]
        description.recorded = [e.get("pattern") for e in annotation.iterfind("dasys:Record", NS)]
