"""libcosimpy alone on an .ssp archive: nothing of the project imported (run by test_other_hosts.py).

    python libcosim_alone.py SYSTEM.ssp STEP_NS N_STEPS INSTANCE.VARIABLE ...

Prints one JSON line: the last value of each observed Real variable, and the project modules imported.
"""
import json
import sys

from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver


def main(path, step_ns, n_steps, columns):
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(path, step_size=step_ns)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    references = {}
    for info in execution.slave_infos():
        for variable in execution.slave_variables(info.index):
            references[f"{info.name.decode()}.{variable.name.decode()}"] = (info.index, variable.reference)
    if not execution.simulate_until(n_steps * step_ns):
        raise SystemExit("libcosim stopped early")
    values = {c: observer.last_real_values(references[c][0], [references[c][1]])[0] for c in columns}
    modules = sorted(m for m in sys.modules if m.split(".")[0] in ("system", "components")
                     and "/resources/" not in (getattr(sys.modules[m], "__file__", "") or ""))
    print(json.dumps({"values": values, "project_modules": modules}))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4:])
