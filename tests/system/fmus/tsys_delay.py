"""Test FMU: sampled gain with one step of delay, y(t+h) = k*u(t), y(t0) = y0 (no feedthrough)."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class TsysDelay(Fmi2Slave):
    description = "y(t+h) = k*u(t)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.k = 1.0
        self.y0 = 0.0
        self.u = 0.0
        self.y = 0.0
        self.register_variable(Real("k", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        self.register_variable(Real("y0", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def enter_initialization_mode(self):
        self.y = self.y0

    def do_step(self, current_time, step_size):
        self.y = self.k * self.u
        return True
