"""Test FMU: Integer and Boolean ports, n(t+h) = n(t) + inc, even = (n % 2 == 0)."""
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer


class TsysCounter(Fmi2Slave):
    description = "counts steps"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.inc = 1
        self.n = 0
        self.register_variable(Integer("inc", causality=Fmi2Causality.input, variability=Fmi2Variability.discrete))
        self.register_variable(Integer("n", causality=Fmi2Causality.output, variability=Fmi2Variability.discrete))
        self.register_variable(Boolean("even", causality=Fmi2Causality.output, variability=Fmi2Variability.discrete,
                                               getter=lambda: self.n % 2 == 0))

    def do_step(self, current_time, step_size):
        self.n += self.inc
        return True
