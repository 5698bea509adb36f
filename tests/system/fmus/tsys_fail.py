"""Test FMU that fails on purpose at t >= fail_time: mode 0 returns False (discard), 1 raises (fatal)."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status


class TsysFail(Fmi2Slave):
    description = "fails at fail_time"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.fail_time = 0.5
        self.mode = 0
        self.u = 0.0
        self.t = 0.0
        self.register_variable(Real("fail_time", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed))
        self.register_variable(Integer("mode", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("t", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if current_time >= self.fail_time - 1e-9:
            if self.mode == 1:
                raise RuntimeError(f"deliberate fatal failure at t={current_time:g}")
            self.log(f"deliberate discard at t={current_time:g}", Fmi2Status.error)
            return False
        self.t = current_time + step_size
        return True
