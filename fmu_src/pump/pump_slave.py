"""Pump FMU: the mud-pump flow rate, ramped linearly from zero to its setpoint."""
from fmu_base import Variable
# pythonfmu's loader finds the slave class by the literal text "class <Name>(Fmi2Slave):".
from fmu_base import TableSlave as Fmi2Slave
from hookload_physics.drive import pump_flow_rate


class Pump(Fmi2Slave):
    """Flow rate into the drill string, evaluated in closed form at each step end."""

    description = "Mud pump: flow rate ramped linearly to a setpoint"
    DEFAULT_EXPERIMENT = (0.0, 30.0, 0.01)
    VARIABLES = (
        Variable("flow_rate_setpoint", "Real", "parameter", "Flow rate after the ramp (37 L/min by default)",
                 start=0.000617, unit="m3/s", minimum=0.0, maximum=0.1),
        Variable("start_time", "Real", "parameter", "Time at which the pump starts",
                 start=0.0, unit="s", minimum=0.0),
        Variable("ramp_time", "Real", "parameter", "Duration of the linear ramp from zero to the setpoint",
                 start=5.0, unit="s", minimum=0.0),
        Variable("pump_flow_rate", "Real", "output", "Flow rate pumped into the drill string", unit="m3/s"),
    )

    def initialize_model(self) -> None:
        self._write_output(self.experiment_start_time)

    def advance(self, current_time: float, step_size: float) -> None:
        self._write_output(current_time + step_size)

    def _write_output(self, time: float) -> None:
        self.values["pump_flow_rate"] = pump_flow_rate(self.values["flow_rate_setpoint"],
                                                       self.values["start_time"],
                                                       self.values["ramp_time"], time)
