"""Test FMU: direct feedthrough y = (a + s*t)*u + b + r*t at the FMU's current time t, computed when y is read."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class TsysAffine(Fmi2Slave):
    description = "y = (a + s*t)*u + b + r*t (direct feedthrough)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.a, self.s, self.b, self.r = 1.0, 0.0, 0.0, 0.0
        self.u = 0.0
        self.t = 0.0
        for name in ("a", "s", "b", "r"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output,
                                    getter=lambda: (self.a + self.s * self.t) * self.u + self.b + self.r * self.t))

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.t = start_time

    def do_step(self, current_time, step_size):
        self.t = current_time + step_size
        return True
