"""String start values from an FMU's own resources, ``resources/start_values/<parameter>.txt``,
in both builds (fmu_src/fmi_native/start_values.c, fmu_src/fmu_base/start_values.py): the file
is the parameter's start value, a value the host sets overrides it, and a file that cannot be
the value fails the end of initialisation with fmi2Error and a message naming the file.  Each
FMU is unpacked under a folder whose name its resource URI must percent-encode."""
from __future__ import annotations

import ctypes
import shutil
from pathlib import Path

import pytest
from fmpy.fmi2 import FMU2Slave

from conftest import FmuInstance
from fmu_base.start_values import ACCEPTED, resource_folder

# A restriction the string reaches within the run (test 1's shallowest shoulder, bigger).
TABLE = "0.2, 0.3, 2000.0, 1500.0, pipe"
PULL = {"block_velocity": 0.1}
STEPS, STEP_S = 600, 1e-3
# pythonfmu's own binary decodes only "%20" of the URI and finds no resources under a folder with
# a '%' in its name: the native build alone is unpacked under one.
FOLDERS = {"pythonfmu": "with space", "native": "with space and 100%"}


@pytest.fixture(params=["pythonfmu", "native"])
def hook_load(request, tmp_path):
    """A factory of HookLoad instances of one build, each from its own copy of the unpacked FMU
    with the given start-value files (parameter -> bytes)."""
    folder, description = request.getfixturevalue("native_unzipped" if request.param == "native"
                                                  else "unzipped")["HookLoad"]
    instances = []

    def make(files: dict[str, bytes]) -> FmuInstance:
        copy = tmp_path / FOLDERS[request.param] / str(len(instances))
        shutil.copytree(folder, copy)
        for name, data in files.items():
            (copy / "resources" / "start_values").mkdir(parents=True, exist_ok=True)
            (copy / "resources" / "start_values" / f"{name}.txt").write_bytes(data)
        instances.append(FmuInstance(copy, description, f"hl{len(instances)}"))
        return instances[-1]

    yield make
    for instance in instances:
        instance.free()


def strings(instance: FmuInstance, *names: str) -> list[str]:
    return [value.decode() for value in instance.slave.getString([instance.variables[n].valueReference
                                                                  for n in names])]


def pulled(instance: FmuInstance, **parameters) -> list[tuple[float, ...]]:
    instance.initialize(**PULL, **parameters)
    return instance.trace(("hook_load", "friction_force"), STEP_S, STEPS)


def file_of(instance: FmuInstance, name: str) -> str:
    return str(Path(instance.slave.unzipDirectory) / "resources" / "start_values" / f"{name}.txt")


def test_a_start_value_file_is_the_parameters_start_value_and_steps_as_the_value_set(hook_load):
    from_file = hook_load({"restrictions": TABLE.encode()})
    default = from_file.variables["annulus_sections"].start
    assert strings(from_file, "restrictions", "annulus_sections") == [TABLE, default]
    traced = pulled(from_file)
    assert traced == pulled(hook_load({}), restrictions=TABLE)
    assert traced != pulled(hook_load({}))          # the restriction counts on this pull
    assert from_file.errors() == ""


def test_rows_of_a_file_may_stand_on_lines_of_their_own(hook_load):
    two_rows = "0.2, 0.3, 2000.0, 1500.0, pipe; 0.6, 0.1, 50.0, 40.0, all"
    on_lines = hook_load({"restrictions": two_rows.replace("; ", ";\r\n  ").encode() + b"\n"})
    assert pulled(on_lines) == pulled(hook_load({}), restrictions=two_rows)


def test_reset_goes_back_to_the_files_value(hook_load):
    instance = hook_load({"restrictions": TABLE.encode()})
    instance.set(restrictions="0.2, 0.3, 1.0, 1.0, pipe")
    instance.slave.reset()
    assert strings(instance, "restrictions") == [TABLE]


def test_a_value_the_host_sets_overrides_the_file_even_a_bad_one(hook_load):
    instance = hook_load({"restrictions": b"not a table", "survey": b"\xff"})
    set_by_host = {"restrictions": TABLE, "survey": "0, 0; 5, 10"}
    assert pulled(instance, **set_by_host) == pulled(hook_load({}), **set_by_host)
    assert instance.errors() == ""


@pytest.mark.parametrize("data, reason", [(b"\xff\xfe0, 0", "it is not UTF-8 text"),
                                          (b"0, 0\0", "it holds a NUL byte"),
                                          (b"0" * (1024 * 1024 + 1), "it is longer than 1048576 bytes")])
def test_a_file_that_is_no_text_fails_initialisation_naming_the_file_and_what_is_accepted(hook_load, data, reason):
    instance = hook_load({"survey": data})
    with pytest.raises(Exception, match="fmi2ExitInitializationMode"):
        pulled(instance)
    assert instance.errors() == (f"HookLoad '{instance.slave.instanceName}': parameter 'survey': its start-value "
                                 f"file {file_of(instance, 'survey')} cannot be its value: {reason}; {ACCEPTED}")


def test_a_table_that_does_not_parse_fails_initialisation_naming_the_file(hook_load):
    instance = hook_load({"restrictions": b"0.2, 0.3, 20, x, pipe"})
    with pytest.raises(Exception, match="fmi2ExitInitializationMode"):
        pulled(instance)
    assert instance.errors() == (f"HookLoad '{instance.slave.instanceName}': parameter 'restrictions', row 1: "
                                 "kinetic_force_N = 'x' is not a finite number; rows are: md_m, length_m, "
                                 "static_force_N, kinetic_force_N, part [all], min_od_m [0.0] (the value of 'restrictions' is the "
                                 f"start-value file {file_of(instance, 'restrictions')})")


@pytest.mark.parametrize("location, folder", [
    ("file:///tmp/a%20b/resources", "/tmp/a b/resources"),
    ("file:/tmp/a%25b/resources/", "/tmp/a%b/resources/"),
    ("FILE://localhost/tmp/x/resources", "/tmp/x/resources"),
    ("file:///C:/fmus/x/resources", "C:/fmus/x/resources"),
    ("/tmp/a b/resources", "/tmp/a b/resources"),           # as pythonfmu's binary passes it on
    ("file://otherhost/tmp/x/resources", None),
    ("http://localhost/x/resources", None),
    ("file:///tmp/a%00b", None),
    ("", None),
])
def test_resource_locations_are_read_as_rfc_8089_file_uris(location, folder):
    assert resource_folder(location) == folder


@pytest.mark.parametrize("form", ["file:{path}", "file://{path}", "file://localhost{path}", "file://LOCALHOST{path}/"])
def test_the_native_layer_reads_each_form_of_a_local_file_uri(native_unzipped, tmp_path, form):
    """fmi2Instantiate called with the URI forms RFC 8089 gives a local file (fmpy writes one)."""
    folder, description = native_unzipped["HookLoad"]
    copy = tmp_path / "a b%"
    shutil.copytree(folder, copy)
    (copy / "resources" / "start_values").mkdir(parents=True)
    (copy / "resources" / "start_values" / "restrictions.txt").write_text(TABLE)
    encoded = (copy / "resources").as_posix().replace("%", "%25").replace(" ", "%20")
    slave = FMU2Slave(guid=description.guid, unzipDirectory=str(copy), modelIdentifier="HookLoad", instanceName="u")
    component = slave.fmi2Instantiate(b"u", 1, description.guid.encode(), form.format(path=encoded).encode(), None,
                                      0, 0)
    assert component
    slave.component = component
    value = (ctypes.c_char_p * 1)()
    reference = (ctypes.c_uint * 1)(slave_reference(description, "restrictions"))
    assert slave.fmi2GetString(component, reference, 1, value) == 0
    assert value[0].decode() == TABLE
    slave.freeInstance()


def slave_reference(description, name: str) -> int:
    return next(v.valueReference for v in description.modelVariables if v.name == name)
