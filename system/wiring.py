"""Precomputed value transfers: the hot loop's data, built once per run.

Every value an instance publishes (connected outputs, recorded variables)
has a slot in one of two stores, a float64 array for Reals and an int32 array
for Integers and Booleans (both are C ints in FMI 2). An instance's
fmi2GetXxx writes straight into its slice of the store; an input batch gathers
its values from the store with one `numpy.take` and hands them to one
fmi2SetXxx. So a step costs one get and at most two sets per instance and
type, and no Python dict is built per step.
"""
import ctypes
from dataclasses import dataclass, field

import numpy as np

from system import graph

C_TYPES = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int}
STORE_OF = {"Real": "real", "Integer": "int", "Boolean": "int"}
NUMPY_OF = {"real": np.float64, "int": np.int32}


@dataclass(eq=False)  # identity semantics: instances live in sets
class Instance:
    """One running FMU instance with its prepared calls.

    `gets` holds tuples (function, component, vr, n, values, call name);
    each set list holds the tuples of `_set_batches`. `sets_ft` are the inputs some output depends on
    (set before reading outputs), `sets_other` the rest (set before fmi2DoStep);
    `init_ft` and `init_other` split them by InitialUnknowns dependencies.
    """

    name: str
    slave: object
    log: object
    stepMultiple: int = 1
    step_size: float = 0.0
    do_step: object = None
    gets: list = field(default_factory=list)
    sets_ft: list = field(default_factory=list)
    sets_other: list = field(default_factory=list)
    init_ft: list = field(default_factory=list)
    init_other: list = field(default_factory=list)
    status: int = 0
    initialized: bool = False   # left initialization mode: fmi2Terminate is allowed from here on

    @property
    def component(self):
        return self.slave.component


@dataclass
class Wiring:
    """Stores, instances and record columns of one run."""

    instances: dict
    stores: dict
    columns: list
    record_slots: list  # (store name, column indices array, slot indices array)


def _function(slave, kind, typ):
    return slave._functions[f"fmi2{kind}{typ}"]


def _slots(description, models):
    """Slot per published (instance, variable), contiguous per instance and type; record columns.

    Published are the connected outputs and the recorded variables; a
    recorded input that is connected reads its source's slot.
    """
    sources = {(c.endElement, c.endConnector): (c.startElement, c.startConnector) for c in description.connections}
    record = []
    for name in _recorded_names(description, models):
        instance, variable = name.split(".", 1)
        key = sources.get((instance, variable), (instance, variable))
        if _variables(models[key[0]])[key[1]].type in STORE_OF:
            record.append((name, key))
    wanted = {(c.startElement, c.startConnector) for c in description.connections} | {k for _, k in record}
    order = {c.name: i for i, c in enumerate(description.elements)}
    slots, counts = {}, {"real": 0, "int": 0}
    for key in sorted(wanted, key=lambda k: (order[k[0]], _variables(models[k[0]])[k[1]].type, k[1])):
        store = STORE_OF[_variables(models[key[0]])[key[1]].type]
        slots[key] = (store, counts[store])
        counts[store] += 1
    return slots, counts, record


_BY_NAME = {}  # id(model description) -> (model description, {name: variable}); keeps ids unique


def _variables(md):
    """{name: ModelVariable} of `md`, computed once per model description."""
    entry = _BY_NAME.get(id(md))
    if entry is None or entry[0] is not md:
        entry = _BY_NAME[id(md)] = (md, {v.name: v for v in md.modelVariables})
    return entry[1]


def _recorded_names(description, models):
    """Qualified names to record: the patterns expanded, else every output of every instance."""
    from system.description import match_recorded
    names = [f"{c.name}.{v.name}" for c in description.elements for v in models[c.name].modelVariables]
    if description.recorded:
        return match_recorded(description.recorded, names)[0]
    outputs = [f"{c.name}.{v.name}" for c in description.elements
               for v in models[c.name].modelVariables if v.causality == "output"]
    return [n for n in outputs if _variables(models[n.split(".", 1)[0]])[n.split(".", 1)[1]].type in C_TYPES]


def _get_batches(instance, md, slots, stores):
    """One get per type over the instance's slots, writing straight into the stores."""
    batches = []
    for typ in ("Real", "Integer", "Boolean"):
        mine = sorted((slot, _variables(md)[var].valueReference) for (inst, var), (store, slot) in slots.items()
                      if inst == instance.name and _variables(md)[var].type == typ)
        if not mine:
            continue
        first, n = mine[0][0], len(mine)  # contiguous by construction of `_slots`
        store = stores[STORE_OF[typ]]
        values = (C_TYPES[typ] * n).from_address(store.ctypes.data + first * store.itemsize)
        vr = (ctypes.c_uint * n)(*[r for _, r in mine])
        batches.append((_function(instance.slave, "Get", typ), instance.slave.component, vr, n, values,
                        f"fmi2Get{typ}"))
    return batches


SMALL = 8  # up to this many values, element copies between ctypes views beat numpy.take


def _set_batches(instance, md, connections, slots, stores):
    """One set per type for `connections` into `instance`, gathering from the stores.

    A batch is (pairs, source view, values view, store, index, values array,
    function, component, vr, n, call name): small batches copy `pairs`
    (destination, slot) between ctypes views, large ones use `store.take`.
    """
    batches = []
    for typ in ("Real", "Integer", "Boolean"):
        mine = [c for c in connections if _variables(md)[c.endConnector].type == typ]
        if not mine:
            continue
        store_name = STORE_OF[typ]
        store = stores[store_name]
        index = np.array([slots[(c.startElement, c.startConnector)][1] for c in mine], dtype=np.intp)
        values = np.zeros(len(mine), dtype=NUMPY_OF[store_name])
        ct_values = (C_TYPES[typ] * len(mine)).from_address(values.ctypes.data)
        source = (C_TYPES[typ] * len(store)).from_address(store.ctypes.data)
        pairs = tuple(enumerate(index.tolist())) if len(mine) <= SMALL else None
        vr = (ctypes.c_uint * len(mine))(*[_variables(md)[c.endConnector].valueReference for c in mine])
        batches.append((pairs, source, ct_values, store, index, values, _function(instance.slave, "Set", typ),
                        instance.slave.component, vr, len(mine), f"fmi2Set{typ}"))
    return batches


def build_wiring(description, models, instances):
    """Allocate stores, then prepare every instance's gets and sets (see module docstring)."""
    slots, counts, record = _slots(description, models)
    stores = {name: np.zeros(max(counts[name], 1), dtype=NUMPY_OF[name]) for name in counts}
    broken = set(description.loopBreaks)
    for name, inst in instances.items():
        md = models[name]
        inst.do_step = inst.slave._functions["fmi2DoStep"]  # the bare ctypes function: no wrapper per call
        inst.gets = _get_batches(inst, md, slots, stores)
        into = [c for c in description.connections if c.endElement == name]
        for initial, ft_attr, other_attr in ((False, "sets_ft", "sets_other"), (True, "init_ft", "init_other")):
            ft = graph.feedthrough_inputs(md, initial)
            sampled = not initial and description.feedthrough == "sampled"
            ft_conns = [c for c in into if c.endConnector in ft and c not in broken and not sampled]
            other = [c for c in into if c not in ft_conns]
            setattr(inst, ft_attr, _set_batches(inst, md, ft_conns, slots, stores))
            setattr(inst, other_attr, _set_batches(inst, md, other, slots, stores))
    record_slots = []
    for store in ("real", "int"):
        cols = [i for i, (_, key) in enumerate(record) if slots[key][0] == store]
        if cols:
            record_slots.append((store, np.array(cols, dtype=np.intp) + 1,
                             np.array([slots[record[i][1]][1] for i in cols], dtype=np.intp)))
    return Wiring(instances, stores, ["time"] + [n for n, _ in record], record_slots)
