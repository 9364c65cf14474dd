"""A test FMU that fails on purpose: from ``fail_time`` on its doStep raises (mode 1), ends
its whole process (mode 2) or asks to stop (mode 3: returns false, which is fmi2Discard), to
prove that the master and the batch survive a broken component and end a run when asked."""
import os

from pythonfmu import Fmi2Causality, Fmi2Slave, Integer, Real


class FaultInjector(Fmi2Slave):
    """Outputs the time it has reached in ``clock``."""

    description = "Test FMU that fails on purpose"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.fail_time = 0.05
        self.mode = 1
        self.clock = 0.0
        self.register_variable(Real("fail_time", causality=Fmi2Causality.parameter, variability="fixed"))
        self.register_variable(Integer("mode", causality=Fmi2Causality.parameter, variability="fixed"))
        self.register_variable(Real("clock", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if current_time + step_size > self.fail_time + 1e-12:
            if self.mode == 2:
                os._exit(3)
            if self.mode == 3:
                return False
            raise RuntimeError(f"injected failure at t = {current_time + step_size:.3f} s")
        self.clock = current_time + step_size
        return True
