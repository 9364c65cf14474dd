"""BlockMotion FMU: the travelling block pulled up by the drawworks, or replayed from a table."""
from fmu_base import ParameterError, Variable
# pythonfmu's loader finds the slave class by the literal text "class <Name>(Fmi2Slave):".
from fmu_base import TableSlave as Fmi2Slave
from hookload_physics.drive import (cruise_velocity, parse_position_table, position_table_is_empty,
                                    pull_kinematics, pull_profile, replay_kinematics)


class BlockMotion(Fmi2Slave):
    """Block position, velocity and acceleration, evaluated in closed form at each step end."""

    description = "Travelling-block motion: trapezoidal drawworks pull or replay of a position table"
    DEFAULT_EXPERIMENT = (0.0, 50.0, 0.01)
    VARIABLES = (
        Variable("motor_frequency", "Real", "parameter", "Drawworks motor frequency during the pull",
                 start=20.0, unit="Hz", above=0.0, maximum=100.0),
        Variable("velocity_per_hz", "Real", "parameter", "Block velocity per hertz of motor frequency",
                 start=0.006, unit="m/s/Hz", above=0.0, maximum=1.0),
        Variable("acceleration", "Real", "parameter",
                 "Block acceleration when speeding up and braking (magnitude)",
                 start=0.05, unit="m/s2", above=0.0, maximum=10.0),
        Variable("pull_distance", "Real", "parameter", "Distance after which the block has stopped",
                 start=4.9, unit="m", above=0.0, maximum=50.0),
        Variable("start_time", "Real", "parameter", "Time at which the pull starts",
                 start=1.0, unit="s", minimum=0.0),
        Variable("position_table", "String", "parameter",
                 "Replayed block positions 't0,x0;t1,x1;...' (s, m), linear in between; "
                 "empty: use the pull profile", start=""),
        Variable("block_position", "Real", "output", "Block position above its start position", unit="m"),
        Variable("block_velocity", "Real", "output", "Block velocity, upward positive", unit="m/s"),
        Variable("block_acceleration", "Real", "output", "Block acceleration, upward positive",
                 unit="m/s2"),
    )

    def initialize_model(self) -> None:
        table = self.values["position_table"]
        if not position_table_is_empty(table):
            try:
                self.model_state = {"replay": parse_position_table(table)}
            except ValueError as error:
                raise ParameterError(str(error)) from None
        else:
            cruise = cruise_velocity(self.values["motor_frequency"], self.values["velocity_per_hz"])
            self.model_state = {"profile": pull_profile(self.values["start_time"], cruise,
                                                        self.values["acceleration"],
                                                        self.values["pull_distance"])}
        self._write_outputs(self.experiment_start_time)

    def advance(self, current_time: float, step_size: float) -> None:
        self._write_outputs(current_time + step_size)

    def _write_outputs(self, time: float) -> None:
        if "replay" in self.model_state:
            motion = replay_kinematics(*self.model_state["replay"], time)
        else:
            motion = pull_kinematics(self.model_state["profile"], time)
        self.values["block_position"] = motion.position
        self.values["block_velocity"] = motion.velocity
        self.values["block_acceleration"] = motion.acceleration
