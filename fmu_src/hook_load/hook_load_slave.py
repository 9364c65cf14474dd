"""The hook-load FMU: drawworks/block, string dynamics and well friction of a drill string
pulled out of an inclined well (physics in :mod:`hookload_physics`)."""
from fmu_base import TableSlave as Fmi2Slave  # pythonfmu finds the slave class by this base name
from hookload_physics import VARIABLES, HookLoadModel

OUTPUTS = tuple(v.name for v in VARIABLES if v.causality == "output")


class HookLoad(Fmi2Slave):
    """Inputs block velocity/position/acceleration and pump flow rate; outputs hook load,
    deadline tension, string positions and velocities and the force budget."""

    VARIABLES = VARIABLES
    DEFAULT_EXPERIMENT = (0.0, 45.0, 1e-3)
    description = "Hook load of a drill string pulled out of an inclined well (lumped mass-spring, Coulomb friction)"
    author = "hookload project"
    version = "0.1.0"
    license = "MIT"

    def initialize_model(self):
        model = HookLoadModel(self.parameters())
        if self.values["block_drive"] == 2:
            model.state.hook_position = self.values["block_position"]
        self.model_state["model"] = model

    def advance(self, current_time, step_size):
        model = self.model_state["model"]
        values = self.values
        position = values["block_position"] if values["block_drive"] == 2 else None
        model.advance(step_size, values["block_velocity"], values["block_acceleration"],
                      values["pump_flow_rate"], position)

    def publish(self):
        outputs = self.model_state["model"].outputs()
        for name in OUTPUTS:
            self.values[name] = outputs[name]
