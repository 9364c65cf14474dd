"""A test FMU that exchanges every value type a connection carries: it counts its steps into an
Integer output and their parity into a Boolean one, and echoes its Integer and Boolean inputs
into outputs of their own, so that a master's Integer and Boolean exchange and recording show."""
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Integer


class ValueTypes(Fmi2Slave):
    """``count`` steps taken, ``odd`` whether their number is odd; ``count_seen`` and
    ``odd_seen`` the inputs ``count_in`` and ``odd_in`` as they were at the step."""

    description = "Test FMU with Integer and Boolean inputs and outputs"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.count = 0
        self.odd = False
        self.count_in = 0
        self.odd_in = False
        self.count_seen = 0
        self.odd_seen = False
        for name in ("count", "count_seen"):
            self.register_variable(Integer(name, causality=Fmi2Causality.output, variability="discrete"))
        for name in ("odd", "odd_seen"):
            self.register_variable(Boolean(name, causality=Fmi2Causality.output, variability="discrete"))
        self.register_variable(Integer("count_in", causality=Fmi2Causality.input, variability="discrete"))
        self.register_variable(Boolean("odd_in", causality=Fmi2Causality.input, variability="discrete"))

    def do_step(self, current_time, step_size):
        self.count_seen, self.odd_seen = self.count_in, self.odd_in
        self.count += 1
        self.odd = self.count % 2 == 1
        return True
