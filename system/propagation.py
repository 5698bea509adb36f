"""Values at a communication point: the order of the feedthrough graph, with its algebraic loops solved.

After the doSteps (and in initialization mode) each instance in the *propagation plan* sets the inputs
its outputs depend on, then its outputs are read, so a direct-feedthrough block adds no step of delay.
The plan is the feedthrough graph's topological order (`graph.instance_order`), where each algebraic
loop (a cycle of the variable graph: connections and declared output dependencies, or all inputs where
an FMU declares none) is one `LoopBlock`: a sweep through its members with its tear variables (outputs)
taken as known, repeated by `system.loops.solve` until they agree with what the sweep computes.
A loop whose members do not really depend on each other costs one sweep more than a broken one.
"""
import logging

import numpy as np

from system import graph, loops
from system.errors import FmuFault

OK, WARNING, ERROR = 0, 1, 3
_log = logging.getLogger("system.master")


class CallFailed(Exception):
    """Raised inside the hot loop; `Master` turns it into an `FmuFault` with the time."""

    def __init__(self, instance, call, status):
        super().__init__(instance, call, status)
        self.instance, self.call, self.status = instance, call, status


def set_inputs(inst, batches):
    """Gather each batch's values from the store and hand them to one setter."""
    for pairs, source, ct_values, store, index, values, function, args, call in batches:
        if pairs is None:
            store.take(index, out=values)
        else:
            for destination, slot in pairs:
                ct_values[destination] = source[slot]
        status = function(*args)
        if status > WARNING:
            raise CallFailed(inst, call, status)


def get_outputs(inst):
    """One getter per type, written straight into the stores (or copied there, `wiring`)."""
    for function, args, post, call in inst.gets:
        status = function(*args)
        if status > WARNING:
            raise CallFailed(inst, call, status)
        if post is not None:
            post()


def evaluate(items, sets_attr="sets_ft"):
    """Walk a plan: each instance sets its feedthrough inputs (`sets_attr`) and publishes its outputs."""
    for item in items:
        if isinstance(item, LoopBlock):
            item.solve(sets_attr)
        else:
            set_inputs(item, getattr(item, sets_attr))
            get_outputs(item)


class LoopError(FmuFault):
    """An algebraic loop did not converge: the run stops like an FMU fault, its rows kept."""

    def __init__(self, loop, time, failure):
        self.loop, self.residual, self.method = loop, failure.residual, failure.method
        super().__init__("", "algebraic loop", time, ERROR, [str(failure)])
        self.args = (str(self),)

    def __str__(self):
        return (f"algebraic loop {self.loop.text} did not converge at t={self.time:.9g}: tear variables "
                f"{', '.join(self.loop.tears)}; largest residual {self.residual:.3g} after {self.method} "
                f"(loop_tolerance {self.loop.tolerance:g}, loop_iterations {self.loop.iterations})")


class LoopBlock:
    """One algebraic loop of the plan: its members' sweep and its tear variables' slots."""

    def __init__(self, text, tears, members, slots, stores, settings):
        self.text, self.tears, self.members = text, tears, members
        self.torn = [(stores[store], slot) for store, slot in slots]
        self.tolerance, self.iterations = settings
        self.clock = None   # () -> the communication point's time, for the error message
        self.sweeps = 0     # total over the run (the benchmark reads it)

    def phase(self, active):
        """The block at a multi-rate phase: only the members communicating there sweep (None if none)."""
        members = [m for m in self.members if m in active]
        if len(members) == len(self.members):
            return self
        if not members:
            return None
        block = LoopBlock.__new__(LoopBlock)
        block.__dict__.update(self.__dict__, members=members)
        return block

    def solve(self, sets_attr):
        def sweep(x):
            for (store, slot), value in zip(self.torn, x):
                store[slot] = value
            for inst in self.members:
                set_inputs(inst, getattr(inst, sets_attr))
                get_outputs(inst)
            return np.array([store[slot] for store, slot in self.torn])
        x0 = np.array([store[slot] for store, slot in self.torn])
        try:
            _, _, used = loops.solve(sweep, x0, self.tolerance, self.iterations)
        except loops.LoopFailure as failure:
            raise LoopError(self, self.clock() if self.clock else float("nan"), failure) from None
        self.sweeps += used


def plan(description, models, wiring, initial, settings):
    """The propagation plan (instances and `LoopBlock`s, in feedthrough order) for one mode.

    `settings` is (loop tolerance, loop iterations). Each loop's tear variables are logged once here.
    """
    instances = wiring.instances
    names = [c.name for c in description.elements]
    if not initial and description.feedthrough == "sampled":
        return [instances[n] for n in names]
    found = graph.loops_with_tears(description, models, initial, candidates=_tearable(wiring))
    torn = {t for loop in found for t in loop["tears"]}
    edges = _instance_edges(description, models, initial, torn)
    merged = {m: i for i, loop in enumerate(found) for m in loop["members"]}
    order = graph.instance_order(_merged_names(names, merged), _merged_edges(edges, merged))
    items = []
    for name in order:
        if not name.startswith("\0loop"):
            items.append(instances[name])
            continue
        loop = found[int(name[5:])]
        members = graph.instance_order([n for n in names if n in loop["members"]],
                                       {a: b & loop["members"] for a, b in edges.items() if a in loop["members"]})
        slots = [wiring.slots[tuple(t.split(".", 1))] for t in loop["tears"]]
        items.append(LoopBlock(loop["text"], loop["tears"], [instances[m] for m in members], slots,
                               wiring.stores, settings))
        _log.info("algebraic loop %s%s: solved at every communication point, tear variables %s",
                  "in initialization mode " if initial else "", loop["text"], ", ".join(loop["tears"]))
    return items


def _tearable(wiring):
    """Outputs that can be a tear variable: connected Reals (a guess and an update need a real number)."""
    return {f"{inst}.{var}" for (inst, var), (store, _) in wiring.slots.items() if store == "real"}


def _instance_edges(description, models, initial, torn):
    """a -> b for unbroken connections into b's feedthrough inputs, except from a torn output."""
    broken = set(description.loopBreaks)
    feedthrough = {name: graph.feedthrough_inputs(md, initial) for name, md in models.items()}
    edges = {}
    for c in description.connections:
        if c in broken or f"{c.startElement}.{c.startConnector}" in torn:
            continue
        if c.endConnector in feedthrough[c.endElement]:
            edges.setdefault(c.startElement, set()).add(c.endElement)
    return edges


def _merged_names(names, merged):
    out, seen = [], set()
    for n in names:
        key = f"\0loop{merged[n]}" if n in merged else n
        if key not in seen:
            seen.add(key)
            out.append(key)
    return out


def _merged_edges(edges, merged):
    def key(n):
        return f"\0loop{merged[n]}" if n in merged else n
    out = {}
    for a, targets in edges.items():
        for b in targets:
            if key(a) != key(b):
                out.setdefault(key(a), set()).add(key(b))
    return out
