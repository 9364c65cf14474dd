"""The hook-load FMU on its own under libcosim (the Open Simulation Platform's C++ master),
driven by a constant block velocity, alone and as several independent instances."""
import math

import numpy as np
import pytest

from hookload_physics import HookLoadModel

libcosim = pytest.importorskip("libcosimpy", reason="libcosimpy (libcosim) is not installed")
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402
from libcosimpy.CosimSlave import CosimLocalSlave  # noqa: E402

STEP_S = 1e-3
STOP_S = 2.0


def run_instances(fmu, velocities):
    """Run one HookLoad instance per block velocity for STOP_S and return their hook loads."""
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_step_size(round(STEP_S * 1e9))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    indices = []
    for number, velocity in enumerate(velocities):
        index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu), instance_name=f"hookload{number}"))
        refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
        execution.real_initial_value(index, refs["block_velocity"], velocity)
        indices.append((index, refs["hook_load"]))
    for _ in range(round(STOP_S / STEP_S)):
        assert execution.step()
    return [observer.last_real_values(index, [ref])[0] for index, ref in indices]


def expected(velocity):
    """The physics run directly with the same input and step."""
    model = HookLoadModel({})
    for _ in range(round(STOP_S / STEP_S)):
        model.advance(STEP_S, velocity, 0.0, 0.0)
    return model.outputs()["hook_load"]


def test_one_instance_matches_the_physics(built_fmus):
    (load,) = run_instances(built_fmus["HookLoad"], [0.12])
    assert load == pytest.approx(expected(0.12), rel=1e-9)
    assert load > 50.0


def test_several_instances_stay_independent(built_fmus):
    velocities = [0.0, 0.06, 0.12]
    loads = run_instances(built_fmus["HookLoad"], velocities)
    assert np.allclose(loads, [expected(v) for v in velocities], rtol=1e-9, atol=1e-12)
    assert len({round(x, 6) for x in loads}) == 3 and not any(math.isnan(x) for x in loads)
