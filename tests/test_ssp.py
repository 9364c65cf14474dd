"""The SSP export: the package's layout and XML, the ``export-ssp`` command, and the hook load
of the package, of the pythonfmu FMUs and of the native ones (``--native``), run in fmpy and
libcosim against our own master with the same (Jacobi) scheme.

Both importers step every component from the outputs of the previous communication point
(Jacobi), so our master runs with ``scheme = "jacobi"``.  fmpy's ``simulate_ssp`` accumulates
its communication points (``time += step``) and libcosim counts time in nanoseconds; both then
differ from our ``k * step`` in the last bit, the block's outputs by ~1e-17, and the hook load
model's stick-slip switching carries that to about 0.01 N (about 1e-4 of the load).  With
fmpy given our communication points the traces agree bit for bit.
"""
from __future__ import annotations

import dataclasses
import shutil
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp import simulation as fmpy_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

from hookload.cli import main
from hookload.cosim import master
from hookload.cosim.ssp import NAMESPACES, SSD_NAME, export_ssp, write_package
from hookload.fmus.native_build import NATIVE_FOLDER, native_fmu_paths
from hookload.scenarios.loading import parse
from hookload.scenarios.resolving import resolve
from hookload.scenarios.scenario import ScenarioError

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {"dry": ROOT / "scenarios" / "test01_20Hz.toml",
             "circulating": ROOT / "scenarios" / "test04_20Hz_circ.toml"}
STOP_S = 3.0
SHORT = [f"simulation.stop_time_s={STOP_S}"]
HOOK_LOAD = "hookload.hook_load"
# Same semantics: 1e-3 N or 1e-6 of the load.  The FMUs take communication points on a 1 ns
# grid, so fmpy's t += h, libcosim's nanoseconds and our k * h give the same steps.
EXACT_N, EXACT_RELATIVE = 1e-3, 1e-6


def cli(*arguments) -> int:
    return main([str(a) for a in arguments])


@pytest.fixture(scope="module")
def packages(built_fmus, fmu_dir, tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("ssp")
    return {case: export_ssp(path, folder / f"{path.stem}.ssp", SHORT, fmu_dir) for case, path in SCENARIOS.items()}


@pytest.fixture(scope="module")
def ours(built_fmus, packages) -> dict[str, master.RunResult]:
    """Our master's Jacobi run of each case, every step recorded (run before any importer)."""
    runs = {}
    for case, path in SCENARIOS.items():
        scenario = resolve(parse(path, [*SHORT, "simulation.scheme=jacobi", "simulation.record_interval_s=0.001"]),
                           built_fmus)
        result = master.simulate(scenario)
        assert result.failure is None, result.failure
        runs[case] = result
    return runs


@pytest.fixture(scope="module")
def native_packages(native_fmu_dir, tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("native_ssp")
    return {case: export_ssp(path, folder / f"{path.stem}.ssp", SHORT, native_fmu_dir, native=True)
            for case, path in SCENARIOS.items()}


@pytest.fixture(scope="module")
def ours_native(native_fmu_dir, native_packages) -> dict[str, master.RunResult]:
    """Our master's Jacobi run of each case with the native FMUs, every step recorded."""
    runs = {}
    for case, path in SCENARIOS.items():
        parsed = parse(path, [*SHORT, "simulation.scheme=jacobi", "simulation.record_interval_s=0.001"])
        result = master.simulate(resolve(parsed, native_fmu_paths(native_fmu_dir, sorted(parsed.project_models))))
        assert result.failure is None, result.failure
        runs[case] = result
    return runs


def _ssd(package: Path) -> ElementTree.Element:
    with zipfile.ZipFile(package) as archive:
        return ElementTree.fromstring(archive.read(SSD_NAME))


def _step(package: Path) -> float:
    found = _ssd(package).find("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/osp:Algorithm/"
                               "osp:FixedStepAlgorithm", NAMESPACES)
    return float(found.get("baseStepSize"))


def _compare(name: str, theirs: np.ndarray, result: master.RunResult) -> tuple[float, float]:
    """Max absolute difference of the hook load over the common steps, and the load's scale."""
    mine = result.signals[HOOK_LOAD][1:]
    steps = min(len(mine), len(theirs))
    assert steps >= round(STOP_S / 0.001) - 1, f"{name}: only {steps} steps to compare"
    difference = float(np.max(np.abs(mine[:steps] - theirs[:steps])))
    print(f"{name}: max |hook load difference| = {difference:.3g} N over {steps} steps")
    return difference, float(np.max(np.abs(mine)))


# -- the package ------------------------------------------------------------------------------

def test_package_holds_the_ssd_fmus_and_one_parameter_set_per_component(packages):
    """HookLoad's own copy (it carries test 1's tables), the others' FMU files as built."""
    with zipfile.ZipFile(packages["dry"]) as archive:
        names = set(archive.namelist())
    assert names == {SSD_NAME, "resources/hookload/HookLoad.fmu", "resources/BlockMotion.fmu", "resources/Pump.fmu",
                     "resources/hookload.ssv", "resources/block.ssv", "resources/pump.ssv"}


def test_ssd_validates_against_the_ssp_schema_and_carries_the_experiment(packages):
    ssd = read_ssd(str(packages["circulating"]))
    assert [component.source for component in ssd.system.elements] == [
        "resources/hookload/HookLoad.fmu", "resources/BlockMotion.fmu", "resources/Pump.fmu"]
    experiment = _ssd(packages["circulating"]).find("ssd:DefaultExperiment", NAMESPACES)
    assert (float(experiment.get("startTime")), float(experiment.get("stopTime"))) == (0.0, STOP_S)
    assert _step(packages["circulating"]) == 0.001
    connections = {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections}
    assert ("pump", "pump_flow_rate", "hookload", "pump_flow_rate") in connections
    assert len(connections) == 4


def test_the_system_carries_openmodelica_s_simulation_information_at_the_scenario_s_step(packages):
    """OMSimulator aborts on a system without it ("[NewSystem] internal error"); after the
    connections, where the SSP schema puts a system's annotations."""
    system = _ssd(packages["circulating"]).find("ssd:System", NAMESPACES)
    annotations = list(system)[-1]
    assert annotations.tag == f"{{{NAMESPACES['ssd']}}}Annotations"
    (master,) = annotations.findall("ssc:Annotation[@type='org.openmodelica']/oms:Annotations/"
                                    "oms:SimulationInformation/oms:FixedStepMaster", NAMESPACES)
    assert master.get("description") == "oms-ma" and float(master.get("stepSize")) == 0.001


def test_parameter_sets_hold_the_scenario_values_typed_as_the_fmus_declare(packages, built_fmus):
    """All but the String values, which the project's FMUs carry (OMSimulator reads none from a
    parameter set and logs an error for each)."""
    scenario = resolve(parse(SCENARIOS["circulating"], SHORT), built_fmus)
    ssd = read_ssd(str(packages["circulating"]))
    for component in ssd.system.elements:
        (binding,) = component.parameterBindings
        values = {p.name: (p.type, p.value) for p in binding.parameterValues[0].parameters}
        expected = scenario.components[component.name].parameters
        strings = {name for name in expected if scenario.components[component.name].variables[name].type == "String"}
        assert strings == ({"annulus_sections", "restrictions"} if component.name == "hookload" else set())
        assert set(values) == set(expected) - strings
        for name in set(expected) - strings:
            value = expected[name]
            declared = scenario.components[component.name].variables[name].type
            assert values[name][0] == declared
            if declared == "Real":
                assert float(values[name][1]) == value
            elif declared == "Boolean":
                assert values[name][1] == ("true" if value else "false")
            else:
                assert values[name][1] == str(value)


@pytest.mark.parametrize("native", [False, True], ids=["pythonfmu", "native"])
def test_the_packages_hookload_has_the_scenarios_tables_with_no_string_set(native, built_fmus, request, tmp_path):
    """HookLoad's copy in the package, loaded alone with fmpy and no String value set, starts with
    the scenario's tables, as its model description says: an importer that passes the FMU no
    String value (OMSimulator) runs the scenario."""
    package = request.getfixturevalue("native_packages" if native else "packages")["dry"]
    with zipfile.ZipFile(package) as archive:
        (tmp_path / "HookLoad.fmu").write_bytes(archive.read("resources/hookload/HookLoad.fmu"))
    fmu = str(tmp_path / "HookLoad.fmu")
    description = fmpy.read_model_description(fmu)
    parameters = resolve(parse(SCENARIOS["dry"], SHORT), built_fmus).components["hookload"].parameters
    tables = {name: parameters[name] for name in ("annulus_sections", "restrictions")}
    assert all(tables.values())
    references = {v.name: v.valueReference for v in description.modelVariables}
    assert {v.name: v.start for v in description.modelVariables if v.name in tables} == tables
    slave = FMU2Slave(guid=description.guid, unzipDirectory=fmpy.extract(fmu, unzipdir=str(tmp_path / "unzipped")),
                      modelIdentifier="HookLoad", instanceName="alone")
    slave.instantiate()
    try:
        values = slave.getString([references[name] for name in tables])
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
    finally:
        slave.terminate()
        slave.freeInstance()
    assert dict(zip(tables, (value.decode() for value in values))) == tables


def test_a_component_given_as_an_fmu_file_gets_its_string_values_in_its_parameter_set(built_fmus, tmp_path):
    """An FMU file may be another project's, which reads no start-value file: its String values
    stay in the parameter set, and the FMU is packed as it is."""
    scenario = resolve(parse(SCENARIOS["dry"], SHORT), built_fmus)
    scenario.components["hookload"] = dataclasses.replace(scenario.components["hookload"], model=None)
    package = write_package(scenario, tmp_path / "file.ssp")
    with zipfile.ZipFile(package) as archive:
        assert archive.read("resources/HookLoad.fmu") == built_fmus["HookLoad"].read_bytes()
        strings = {p.get("name"): p.find("ssv:String", NAMESPACES).get("value")
                   for p in ElementTree.fromstring(archive.read("resources/hookload.ssv")).iter(
                       f"{{{NAMESPACES['ssv']}}}Parameter") if p.find("ssv:String", NAMESPACES) is not None}
    assert strings == {name: scenario.components["hookload"].parameters[name]
                       for name in ("annulus_sections", "restrictions")}


# -- the command ------------------------------------------------------------------------------

def test_export_ssp_command_writes_the_package(built_fmus, fmu_dir, tmp_path, capsys):
    out = tmp_path / "sub" / "test01.ssp"
    out.parent.mkdir()
    assert cli("export-ssp", SCENARIOS["dry"], "-o", out, "--stop-time", 2, "--fmu-dir", fmu_dir) == 0
    assert capsys.readouterr().out.strip() == str(out)
    experiment = _ssd(out).find("ssd:DefaultExperiment", NAMESPACES)
    assert float(experiment.get("stopTime")) == 2.0
    assert [p.name for p in tmp_path.joinpath("sub").iterdir()] == ["test01.ssp"]


def test_export_ssp_native_command_packages_the_native_fmus(native_fmu_dir, tmp_path, capsys):
    out = tmp_path / "native.ssp"
    assert cli("export-ssp", SCENARIOS["dry"], "-o", out, "--stop-time", 1, "--fmu-dir", native_fmu_dir,
               "--native") == 0
    assert capsys.readouterr().out.strip() == str(out)
    with zipfile.ZipFile(out) as archive:
        for model in ("BlockMotion", "Pump"):
            packed = archive.read(f"resources/{model}.fmu")
            assert packed == (native_fmu_dir / NATIVE_FOLDER / f"{model}.fmu").read_bytes()
        with zipfile.ZipFile(archive.open("resources/hookload/HookLoad.fmu")) as copy, \
                zipfile.ZipFile(native_fmu_dir / NATIVE_FOLDER / "HookLoad.fmu") as built:
            added = {f"resources/start_values/{name}.txt" for name in ("annulus_sections", "restrictions")}
            assert set(copy.namelist()) == set(built.namelist()) | added
            assert all(copy.read(entry) == built.read(entry) for entry in built.namelist()
                       if entry != "modelDescription.xml")


def test_export_ssp_command_exits_2_on_a_bad_scenario_and_writes_nothing(fmu_dir, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('extends = "%s"\n[simulation]\nstep_s = -1.0\n' % (ROOT / "scenarios" / "common" / "lab_rig.toml"))
    out = tmp_path / "bad.ssp"
    assert cli("export-ssp", bad, "-o", out, "--stop-time", 1, "--fmu-dir", fmu_dir) == 2
    error = capsys.readouterr().err
    assert "bad.toml" in error and "simulation.step_s" in error
    assert not out.exists()


def test_export_ssp_help_shows_an_example(capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli("export-ssp", "--help")
    assert exit_info.value.code == 0
    assert "example:\n  hookload export-ssp scenarios/test01_20Hz.toml -o test01.ssp" in capsys.readouterr().out


# -- fmpy -------------------------------------------------------------------------------------

def _fmpy_parameter_set(package: Path) -> ParameterSet:
    """Every component's parameter set as the one system-level set ``simulate_ssp`` applies
    (it ignores the SSD's bindings and wants names prefixed with the component)."""
    merged = ParameterSet(name=package.stem)
    for component in read_ssd(str(package)).system.elements:
        for binding in component.parameterBindings:
            for values in binding.parameterValues:
                merged.parameters += [Parameter(name=f"{component.name}.{p.name}", type=p.type, value=p.value)
                                      for p in values.parameters]
    return merged


@pytest.fixture
def fmpy_setting_strings(monkeypatch):
    """fmpy 0.3.32's simulate_ssp raises 'Unsupported type: String' for a String parameter and
    sets a Boolean parameter 'false' to true: set those two types as the SSV writes them."""
    stock = fmpy_ssp.set_value

    def set_value(component, name, value):
        variable = component.variables[name]
        if variable.type == "String":
            component.fmu.setString([variable.valueReference], [value])
        elif variable.type == "Boolean" and isinstance(value, str):
            component.fmu.setBoolean([variable.valueReference], [value in ("true", "1")])
        else:
            stock(component, name, value)

    monkeypatch.setattr(fmpy_ssp, "set_value", set_value)


def _run_fmpy(package: Path) -> np.ndarray:
    result = fmpy_ssp.simulate_ssp(str(package), start_time=0.0, stop_time=STOP_S, step_size=_step(package),
                                   parameter_set=_fmpy_parameter_set(package))
    return result[HOOK_LOAD]


@pytest.mark.parametrize("case", list(SCENARIOS))
def test_fmpy_simulate_ssp_matches_our_jacobi_master(case, packages, ours, fmpy_setting_strings):
    difference, scale = _compare(f"fmpy {case}", _run_fmpy(packages[case]), ours[case])
    assert difference <= max(EXACT_N, EXACT_RELATIVE * scale)


@pytest.mark.parametrize("case", list(SCENARIOS))
def test_native_package_in_fmpy_matches_our_jacobi_master_and_the_pythonfmu_run(case, native_packages, ours,
                                                                               ours_native, fmpy_setting_strings):
    assert np.array_equal(ours_native[case].signals[HOOK_LOAD], ours[case].signals[HOOK_LOAD])
    with zipfile.ZipFile(native_packages[case]) as archive, zipfile.ZipFile(
            archive.open("resources/hookload/HookLoad.fmu")) as fmu:
        assert "binaries/linux64/HookLoad.so" in fmu.namelist() and "sources/model.c" in fmu.namelist()
    difference, _ = _compare(f"fmpy native {case}", _run_fmpy(native_packages[case]), ours_native[case])
    assert difference == 0.0       # the native FMUs step on the 1 ns grid, with no Python in between


def test_an_unconnected_input_gets_no_connector_and_fmpy_runs_it(built_fmus, fmu_dir, tmp_path,
                                                                   fmpy_setting_strings):
    without_pump = tmp_path / "no_pump.toml"
    without_pump.write_text(f'extends = "{SCENARIOS["dry"].as_posix()}"\n'
                            '[[connections]]\nfrom = "block.block_velocity"\nto = "hookload.block_velocity"\n')
    package = export_ssp(without_pump, tmp_path / "no_pump.ssp", ["simulation.stop_time_s=0.05"], fmu_dir)
    connectors = _ssd(package).findall(
        "ssd:System/ssd:Elements/ssd:Component[@name='hookload']/ssd:Connectors/ssd:Connector", NAMESPACES)
    assert {c.get("name") for c in connectors if c.get("kind") == "input"} == {"block_velocity"}
    result = fmpy_ssp.simulate_ssp(str(package), stop_time=0.05, step_size=0.001,
                                   parameter_set=_fmpy_parameter_set(package))
    assert np.all(np.isfinite(result[HOOK_LOAD]))


# -- libcosim ---------------------------------------------------------------------------------

@pytest.mark.parametrize("native", [False, True], ids=["pythonfmu", "native"])
@pytest.mark.parametrize("case", list(SCENARIOS))
def test_libcosim_runs_the_package_and_matches_our_jacobi_master(case, native, request):
    packages = request.getfixturevalue("native_packages" if native else "packages")
    ours = request.getfixturevalue("ours_native" if native else "ours")
    pytest.importorskip("libcosimpy", reason="libcosimpy (the Open Simulation Platform's libcosim) is not installed")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(packages[case]))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    slaves = {"hookload": None, "block": None}
    references = {}
    for name in slaves:
        slaves[name] = execution.slave_index_from_instance_name(name)
        references[name] = {v.name.decode(): v.reference for v in execution.slave_variables(slaves[name])}
    steps = round(STOP_S / _step(packages[case]))
    hook_load, block_velocity = np.zeros(steps), np.zeros(steps)
    for k in range(steps):
        assert execution.step(), f"libcosim step {k} failed"
        hook_load[k] = observer.last_real_values(slaves["hookload"], [references["hookload"]["hook_load"]])[0]
        block_velocity[k] = observer.last_real_values(slaves["block"], [references["block"]["block_velocity"]])[0]
    assert execution.status().current_time == round(STOP_S * 1e9)
    assert np.max(np.abs(block_velocity - ours[case].signals["block.block_velocity"][1:])) < 1e-15
    difference, scale = _compare(f"libcosim {'native ' if native else ''}{case}", hook_load, ours[case])
    assert difference <= (0.0 if native else max(EXACT_N, EXACT_RELATIVE * scale))


def test_two_fmu_files_of_one_name_are_refused_with_both_keys(built_fmus, tmp_path):
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        shutil.copy(built_fmus["Pump"], tmp_path / folder / "Pump.fmu")
    scenario = tmp_path / "two_pumps.toml"
    scenario.write_text('[simulation]\nstop_time_s = 1.0\nstep_s = 0.01\n'
                        '[components.first]\nfmu = "a/Pump.fmu"\n[components.second]\nfmu = "b/Pump.fmu"\n')
    with pytest.raises(ScenarioError) as error:
        export_ssp(scenario, tmp_path / "two_pumps.ssp")
    assert "two_pumps.toml: components.second.fmu" in str(error.value)
    assert "components.first" in str(error.value)
    assert not (tmp_path / "two_pumps.ssp").exists()
