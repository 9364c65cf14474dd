"""Hostile input never crashes a host: String parameters with format specifiers, very long
text and bytes that are not UTF-8, in fmpy and in the plain C host; non-finite Real inputs;
parameters whose cost would grow without bound."""
from __future__ import annotations

import ctypes
import math

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2String, fmi2ValueReference

from test_c_host import host, python_environment, run_host  # noqa: F401  (fixture)

ERROR = 3
FORMAT_TEXT = b"3.21, %s%s%s%s%s%n%n, 0.052"
HOSTILE = {
    "format specifiers": FORMAT_TEXT,
    "very long text": b"1, " * 15000,  # 45 kB: beyond any fixed buffer, within one command-line argument
    "a byte that is never UTF-8": b"3.21, \xff\xfe, 0.052",
    "an overlong encoding": b"3.21, \xc0\xaf, 0.052",
    "a surrogate": b"3.21, \xed\xa0\x80, 0.052",
    "a truncated sequence": b"3.21, 0.052\xe2\x82",
}


def _is_utf8(value: bytes) -> bool:
    try:
        value.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return True


def _string_parameters(unzipped) -> list[tuple[str, str]]:
    return [(model, variable.name) for model, (_, description) in sorted(unzipped.items())
            for variable in description.modelVariables if variable.type == "String"]


def _set_string(instance, name: str, value: bytes) -> int:
    """fmi2SetString with raw bytes, straight through the FMU's library; its status."""
    function = instance.slave.dll.fmi2SetString
    function.restype = ctypes.c_int
    function.argtypes = [ctypes.c_void_p, ctypes.POINTER(fmi2ValueReference), ctypes.c_size_t,
                         ctypes.POINTER(fmi2String)]
    references = (fmi2ValueReference * 1)(instance.variables[name].valueReference)
    return function(instance.slave.component, references, 1, (fmi2String * 1)(value))


def test_every_fmu_has_string_parameters_to_try(unzipped):
    assert {model for model, _ in _string_parameters(unzipped)} >= {"HookLoad", "BlockMotion"}


@pytest.mark.parametrize("kind", sorted(HOSTILE))
def test_hostile_string_parameters_in_fmpy(instantiate, unzipped, kind):
    value = HOSTILE[kind]
    for model, name in _string_parameters(unzipped):
        instance = instantiate(model)
        instance.slave.setupExperiment(startTime=0.0)
        instance.slave.enterInitializationMode()
        status = _set_string(instance, name, value)
        if not _is_utf8(value):
            assert status == ERROR, f"{model}.{name}: {kind} accepted"
            assert "not UTF-8 text" in instance.errors() and str(instance.variables[name].valueReference) in \
                instance.errors()
            instance.slave.exitInitializationMode()   # refused before Python: the instance goes on
            instance.step(0.01)
            continue
        assert status == 0
        try:
            instance.slave.exitInitializationMode()
        except FMICallException as error:
            assert error.status == ERROR
            assert f"'{name}'" in instance.errors(), instance.errors()[:300]
            if value == FORMAT_TEXT:
                assert "%s%s%s%s%s%n%n" in instance.errors()
        instance.free()


@pytest.mark.parametrize("kind", sorted(HOSTILE))
def test_hostile_string_parameters_in_the_c_host(host, unzipped, kind):  # noqa: F811
    value = HOSTILE[kind]
    for model, name in _string_parameters(unzipped):
        output = {"HookLoad": "hook_load", "BlockMotion": "block_position", "Pump": "pump_flow_rate"}[model]
        result = run_host(host, unzipped, python_environment(), model=model,
                          input_name="block_velocity" if model == "HookLoad" else None, output_name=output,
                          steps=10, strings={name: value})
        stderr = result.stderr.decode("utf-8", "replace")
        assert result.returncode in (0, 1), f"{model}.{name}, {kind}: exit status {result.returncode}\n{stderr[-500:]}"
        if not _is_utf8(value):
            assert result.returncode == 1 and "not UTF-8 text" in stderr
        elif result.returncode == 1:
            assert f"'{name}'" in stderr
            if value == FORMAT_TEXT:
                assert "%s%s%s%s%s%n%n" in stderr


def _real_inputs(unzipped) -> list[tuple[str, str]]:
    return [(model, variable.name) for model, (_, description) in sorted(unzipped.items())
            for variable in description.modelVariables if variable.causality == "input" and variable.type == "Real"]


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_real_inputs_are_refused_with_their_name(instantiate, unzipped, value):
    inputs = _real_inputs(unzipped)
    assert len(inputs) >= 4
    for model, name in inputs:
        instance = instantiate(model)
        instance.initialize()
        instance.step(0.001)
        with pytest.raises(FMICallException) as refused:
            instance.set(**{name: value})
        assert refused.value.status == ERROR
        assert f"input '{name}' = {value!r} refused" in instance.errors()


def test_a_finite_input_is_taken(instantiate):
    instance = instantiate("HookLoad")
    instance.initialize()
    instance.set(block_velocity=0.05, pump_flow_rate=1e-4)
    instance.step(0.001)
    assert not instance.errors()


@pytest.mark.parametrize("parameters, message", [
    ({"friction_noise_interval": 1e-9}, "parameter 'friction_noise_interval' = 1e-09 s: accepted >= "
                                        "max_internal_step = 0.001 s"),
    ({"max_internal_step": 1e-9}, "parameter 'max_internal_step' = 1e-09 is out of range; accepted: [1e-06, inf) s"),
])
def test_parameters_whose_cost_grows_without_bound_are_bounded(instantiate, parameters, message):
    instance = instantiate("HookLoad")
    with pytest.raises(FMICallException):
        instance.initialize(friction_noise_amplitude=0.02, **parameters)
    assert message in instance.errors()


def test_a_noise_interval_of_one_internal_step_is_accepted(instantiate):
    instance = instantiate("HookLoad")
    instance.initialize(friction_noise_amplitude=0.02, friction_noise_interval=1e-3, block_velocity=0.1)
    instance.step(0.01)
    assert not instance.errors()


@pytest.mark.parametrize("value, message", [
    (-0.1, "parameter 'geometry_refresh_distance' = -0.1 is out of range; accepted: [0, 10] m"),
    (10.5, "parameter 'geometry_refresh_distance' = 10.5 is out of range; accepted: [0, 10] m"),
    (float("nan"), "parameter 'geometry_refresh_distance' = nan refused: not a finite number"),
])
@pytest.mark.parametrize("build", ["pythonfmu", "native"])
def test_a_geometry_refresh_distance_out_of_its_range_is_refused(request, build, value, message):
    instance = request.getfixturevalue("instantiate" if build == "pythonfmu" else "instantiate_native")("HookLoad")
    with pytest.raises(FMICallException):
        instance.initialize(geometry_refresh_distance=value)
    assert message in instance.errors()


@pytest.mark.parametrize("build", ["pythonfmu", "native"])
def test_a_geometry_refresh_distance_in_its_range_is_taken(request, build):
    instance = request.getfixturevalue("instantiate" if build == "pythonfmu" else "instantiate_native")("HookLoad")
    instance.initialize(geometry_refresh_distance=0.1, survey="0, 0; 2, 30, 10; 6, 80, 40", block_velocity=0.1)
    instance.step(0.01)
    assert not instance.errors()
