"""modelDescription.xml of the project's FMUs, written from the adapters' port tables (FMI 2 and FMI 3).

pythonfmu 0.7.0 writes no units, no output dependencies and no
ModelStructure/InitialUnknowns (so `fmpy.validation.validate_fmu` refuses
its FMUs). `complete_model_description` rewrites its FMI 2 description from
the same port tables the adapters declare (`components/interfaces.py`): unit
and description of every variable, start values with full precision, unit
definitions, Outputs with their direct-feedthrough dependencies,
InitialUnknowns with their dependencies in initialization mode.
`fmi3_model_description` turns that FMI 2 description into the FMI 3.0 one of
the same FMU: the same names, value references, units, descriptions, starts
and dependencies, FMI 3's types (Float64, Int32, Boolean, String) and its
independent variable `time`. Used by build.py only (no FMI runtime here).
"""
import xml.etree.ElementTree as ET

# Base-unit exponents of every unit the port tables use (FMI 2.0 UnitDefinitions).
UNITS = {"m": {"m": 1}, "rad": {"rad": 1}, "s": {"s": 1}, "kg": {"kg": 1},
         "m/s": {"m": 1, "s": -1}, "rad/s": {"rad": 1, "s": -1},
         "m/s2": {"m": 1, "s": -2}, "rad/s2": {"rad": 1, "s": -2},
         "N": {"kg": 1, "m": 1, "s": -2}, "N.m": {"kg": 1, "m": 2, "s": -2}, "J": {"kg": 1, "m": 2, "s": -2},
         "N.s": {"kg": 1, "m": 1, "s": -1}, "N.m.s": {"kg": 1, "m": 2, "s": -1}, "kg.m2": {"kg": 1, "m": 2},
         "1/s": {"s": -1}, "1/s2": {"s": -2}}


def ports_by_name(cls):
    return {port.name: port for _, _, ports in cls.PORTS for port in ports}


def complete_model_description(xml_bytes, cls, generation_tool=None):
    """Add units, full-precision starts, unit definitions and the whole ModelStructure."""
    root = ET.fromstring(xml_bytes)
    if generation_tool:
        root.set("generationTool", generation_tool)
    ports = ports_by_name(cls)
    variables = root.find("ModelVariables").findall("ScalarVariable")
    index = {v.get("name"): i + 1 for i, v in enumerate(variables)}
    used_units = set()
    for var in variables:
        port = ports[var.get("name")]
        typed = var[0]
        if port.unit:
            typed.set("unit", port.unit)
            used_units.add(port.unit)
        if typed.get("start") is not None and port.kind == "Real":
            typed.set("start", repr(float(port.start)))
    _insert_unit_definitions(root, sorted(used_units))
    _write_model_structure(root, variables, index, ports)
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def _insert_unit_definitions(root, units):
    """UnitDefinitions for `units` (replacing any there), right after CoSimulation as the schema orders it."""
    if not units:
        return
    if root.find("UnitDefinitions") is not None:
        root.remove(root.find("UnitDefinitions"))
    definitions = ET.Element("UnitDefinitions")
    for name in units:
        unit = ET.SubElement(definitions, "Unit", name=name)
        ET.SubElement(unit, "BaseUnit", {k: str(v) for k, v in UNITS[name].items()})
    position = list(root).index(root.find("CoSimulation")) + 1   # schema order: right after CoSimulation
    root.insert(position, definitions)


def _write_model_structure(root, variables, index, ports):
    structure = root.find("ModelStructure")
    for child in list(structure):
        structure.remove(child)
    outputs = [v for v in variables if v.get("causality") == "output"]
    parameters = [index[v.get("name")] for v in variables if v.get("causality") == "parameter"]
    if not outputs:
        return
    node = ET.SubElement(structure, "Outputs")
    for var in outputs:
        deps = sorted(index[n] for n in ports[var.get("name")].depends_on)
        _unknown(node, index[var.get("name")], deps)
    node = ET.SubElement(structure, "InitialUnknowns")
    for var in sorted(outputs, key=lambda v: index[v.get("name")]):
        port = ports[var.get("name")]
        init_deps = port.depends_on if port.init_depends_on is None else port.init_depends_on
        _unknown(node, index[var.get("name")], sorted({index[n] for n in init_deps} | set(parameters)))


def _unknown(parent, index, dependencies):
    attrib = {"index": str(index), "dependencies": " ".join(map(str, dependencies))}
    if dependencies:
        attrib["dependenciesKind"] = " ".join(["dependent"] * len(dependencies))
    ET.SubElement(parent, "Unknown", attrib)




# ------------------------------------------------------------------ FMI 3.0

FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
FMI3_CAPABILITIES = {"canGetAndSetFMUstate": "canGetAndSetFMUState", "canSerializeFMUstate": "canSerializeFMUState",
                     "canHandleVariableCommunicationStepSize": "canHandleVariableCommunicationStepSize",
                     "needsExecutionTool": "needsExecutionTool",
                     "canBeInstantiatedOnlyOncePerProcess": "canBeInstantiatedOnlyOncePerProcess"}


def fmi3_model_description(fmi2_xml, generation_tool):
    """The FMI 3.0 modelDescription of the FMU that `fmi2_xml` (a completed FMI 2 one) describes.

    Returns (xml bytes, value reference of the independent variable `time`, which FMI 3 requires and
    the binary answers itself). The FMI 2 GUID becomes the instantiation token.
    """
    old = ET.fromstring(fmi2_xml)
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "3.0", "modelName": old.get("modelName"), "instantiationToken": old.get("guid"),
        "description": old.get("description", ""), "generationTool": generation_tool,
        "generationDateAndTime": old.get("generationDateAndTime"),
        "variableNamingConvention": old.get("variableNamingConvention", "structured")})
    cosimulation = old.find("CoSimulation")
    ET.SubElement(root, "CoSimulation", dict(
        {"modelIdentifier": cosimulation.get("modelIdentifier"), "hasEventMode": "false"},
        **{new: cosimulation.get(name) for name, new in FMI3_CAPABILITIES.items() if cosimulation.get(name)}))
    units = old.find("UnitDefinitions")
    if units is None or units.find("Unit[@name='s']") is None:   # `time` needs the second
        _insert_unit_definitions(old, sorted({u.get("name") for u in old.iter("Unit")} | {"s"}))
    for section in ("UnitDefinitions", "LogCategories", "DefaultExperiment"):
        if old.find(section) is not None:
            root.append(old.find(section))
    variables = old.find("ModelVariables").findall("ScalarVariable")
    time_reference = 1 + max(int(v.get("valueReference")) for v in variables)
    model_variables = ET.SubElement(root, "ModelVariables")
    ET.SubElement(model_variables, "Float64", name="time", valueReference=str(time_reference), causality="independent",
                  variability="continuous", description="simulation time", unit="s")
    for variable in variables:
        model_variables.append(_fmi3_variable(variable))
    _fmi3_model_structure(root, old, [int(v.get("valueReference")) for v in variables])
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True), time_reference


def _fmi3_variable(variable):
    typed = variable[0]
    attributes = {key: variable.get(key) for key in ("name", "valueReference", "description", "causality",
                                                      "variability", "initial") if variable.get(key) is not None}
    attributes.update({key: typed.get(key) for key in ("unit", "min", "max") if typed.get(key) is not None})
    element = ET.Element(FMI3_TYPES[typed.tag], attributes)
    start = typed.get("start")
    if start is not None and typed.tag == "String":
        ET.SubElement(element, "Start", value=start)
    elif start is not None:
        element.set("start", start)
    return element


def _fmi3_model_structure(root, old, references):
    """FMI 2's Unknown elements (1-based indices) as FMI 3's Output and InitialUnknown (value references)."""
    structure = ET.SubElement(root, "ModelStructure")
    for section, tag in (("Outputs", "Output"), ("InitialUnknowns", "InitialUnknown")):
        node = old.find("ModelStructure").find(section)
        for unknown in [] if node is None else node.findall("Unknown"):
            attributes = {"valueReference": str(references[int(unknown.get("index")) - 1])}
            dependencies = (unknown.get("dependencies") or "").split()
            attributes["dependencies"] = " ".join(str(references[int(i) - 1]) for i in dependencies)
            if dependencies:
                attributes["dependenciesKind"] = " ".join(["dependent"] * len(dependencies))
            ET.SubElement(structure, tag, attributes)
