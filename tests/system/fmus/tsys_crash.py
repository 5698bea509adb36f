"""Test FMU that kills the process hosting it when x > threshold, as a segfaulting or exiting FMU would.

y integrates x (y(t + h) = y(t) + x h), so a run's final y is x times its duration. At its first step
a run appends "x pid" to the file `journal` (if set): the tests count how often each run was started,
and by which process. Then, if x > threshold, the FMU kills its host: `how` 0 calls os._exit(exit_code),
1 reads address 0 (SIGSEGV). Each step sleeps `pause` seconds, to give runs a duration.
"""
import ctypes
import os
import time

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String


class TsysCrash(Fmi2Slave):
    description = "dies for x > threshold"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.x, self.threshold, self.how, self.exit_code, self.pause = 0.0, 0.5, 0, 3, 0.0
        self.journal = ""
        self.y = 0.0
        for name in ("x", "threshold", "pause"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        for name in ("how", "exit_code"):
            self.register_variable(Integer(name, causality=Fmi2Causality.parameter,
                                           variability=Fmi2Variability.fixed))
        self.register_variable(String("journal", causality=Fmi2Causality.parameter,
                                      variability=Fmi2Variability.fixed))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if current_time == 0.0:
            self._started()
        time.sleep(self.pause)
        self.y += self.x * step_size
        return True

    def _started(self):
        if self.journal:
            with open(self.journal, "a") as stream:
                stream.write(f"{self.x!r} {os.getpid()}\n")
        if self.x > self.threshold:
            if self.how == 1:
                ctypes.string_at(0)      # SIGSEGV in the host process
            os._exit(self.exit_code)
