"""Test FMU in FMI 3.0, made with pythonfmu3: explicit Euler integrator x(t+h) = x(t) + h*u(t), output x."""
from pythonfmu3 import Fmi3Causality, Fmi3Slave, Fmi3Variability, Float64


class Tsys3Integrator(Fmi3Slave):
    description = "x(t+h) = x(t) + h*u(t), in FMI 3.0"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.time = 0.0
        self.x0 = 0.0
        self.u = 0.0
        self.x = 0.0
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous))
        self.register_variable(Float64("x0", causality=Fmi3Causality.parameter, variability=Fmi3Variability.fixed))
        self.register_variable(Float64("u", causality=Fmi3Causality.input))
        self.register_variable(Float64("x", causality=Fmi3Causality.output))

    def enter_initialization_mode(self):
        self.x = self.x0

    def do_step(self, current_time, step_size):
        self.x = self.x + step_size * self.u
        self.time = current_time + step_size
        return True
