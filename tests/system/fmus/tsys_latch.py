"""Test FMU: u_init keeps the input u seen at fmi2ExitInitializationMode (InitialUnknown depending on u)."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class TsysLatch(Fmi2Slave):
    description = "latches u at the end of initialization"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.u_init = 0.0
        self.latched = False
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("u_init", causality=Fmi2Causality.output,
                                    getter=lambda: self.u_init if self.latched else self.u))

    def exit_initialization_mode(self):
        self.u_init, self.latched = self.u, True

    def do_step(self, current_time, step_size):
        return True
