"""The native FMUs cross-compiled for every platform (``hookload build --native --platforms all``):
each binary is of its platform's format and architectures and exports the FMI 2.0 co-simulation
functions; the win64 binaries run under Wine and the aarch64-linux ones under qemu-user, each
from a build of the C host tests/c_host/hookload_host.c for that platform, and step bit for bit
as the linux64 binaries in the same host where the model calls no C library function that rounds
differently there (HookLoad in a straight well, the drives), and within a measured bound where
it does (HookLoad in a deviated well: the platforms' hypot, sin, cos, pow and log1p differ in the
last bit for some arguments, docs/guide/platforms.md).  The darwin64 binaries are checked, not
run: nothing here runs macOS.  A test skips, naming what to install, where a cross compiler, Wine or qemu is
missing (.ci/run installs them)."""
from __future__ import annotations

import logging
import os
import shutil
import subprocess
import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description

from hookload import cli
from hookload.fmus import binary_formats
from hookload.fmus.build import FmuBuildError
from hookload.fmus.native_build import NATIVE_FOLDER, build_native_fmus, cosimulation_functions, fmu_platforms
from hookload.fmus.platforms import HOST, PLATFORMS, binary_problems, compiler_commands
from test_c_host import FMPY_HEADERS, HOST_SOURCE

MODELS = ("HookLoad", "Pump", "BlockMotion")
STEP_S = 0.001
STEPS = 1500
# The String parameters each model's run sets: HookLoad's restrictions in its straight well,
# BlockMotion's position table.
STRINGS = {"HookLoad": {"restrictions": b"0.2, 0.3, 2.0, 1.5, pipe"}, "Pump": {},
           "BlockMotion": {"position_table": b"0,0; 0.4,0.1; 1.25,0.3; 2,0.5"}}
# A deviated well: each element's normal force goes through hypot, sin and cos every step.
SURVEY = b"0, 80; 3, 84, 5; 6, 88, 12"
# The largest difference of an output from linux64's over the run, relative to the output's
# largest magnitude: measured 1.0e-9 (aarch64-linux) and 1.5e-10 (win64).
DEVIATED_WELL_BOUND = 5e-9
INPUTS = {"HookLoad": "block_velocity"}
BLOCK_VELOCITY = 0.1   # m/s
QEMU_LIBRARIES = Path("/usr/aarch64-linux-gnu")   # Debian's arm64 C library (libc6-arm64-cross)


def _buildable() -> dict[str, str | None]:
    """Each platform: None if its compiler is here, else what to install."""
    reasons = {}
    for name, platform in PLATFORMS.items():
        try:
            compiler_commands(platform)
            reasons[name] = None
        except FmuBuildError as error:
            reasons[name] = str(error)
    return reasons


BUILDABLE = _buildable()


def needs(platform: str) -> None:
    if BUILDABLE[platform]:
        pytest.skip(BUILDABLE[platform])


class _Warnings(logging.Handler):
    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage())


@pytest.fixture(scope="module")
def cross_build(tmp_path_factory) -> tuple[dict[str, Path], list[str]]:
    """The native FMUs built for every platform whose compiler is here, once, and the warnings
    the build logged (a compiler's warnings among them)."""
    folder = tmp_path_factory.mktemp("cross_build") / NATIVE_FOLDER
    names = tuple(name for name, reason in BUILDABLE.items() if reason is None)
    warnings = _Warnings()
    logging.getLogger("hookload").addHandler(warnings)
    try:
        paths = build_native_fmus(folder, platform_names=names)
    finally:
        logging.getLogger("hookload").removeHandler(warnings)
    return {path.stem: path for path in paths}, warnings.messages


@pytest.fixture(scope="module")
def cross_fmus(cross_build) -> dict[str, Path]:
    return cross_build[0]


def test_every_platform_compiles_without_a_warning(cross_build):
    """-Wall -Wextra on GCC, MinGW-w64 and clang (zig cc) alike."""
    assert cross_build[1] == []


@pytest.fixture(scope="module")
def cross_unzipped(cross_fmus, tmp_path_factory) -> dict[str, tuple[Path, object]]:
    root = tmp_path_factory.mktemp("cross_unzipped")
    return {name: (Path(extract(str(path), unzipdir=str(root / name))), read_model_description(str(path)))
            for name, path in cross_fmus.items()}


@pytest.mark.parametrize("platform", list(PLATFORMS))
def test_each_platform_s_binary_is_its_format_and_exports_the_fmi2_functions(cross_fmus, platform):
    needs(platform)
    functions = cosimulation_functions()
    assert len(functions) == 34 and "fmi2DoStep" in functions and "fmi2SetTime" not in functions
    expected = PLATFORMS[platform]
    for model, fmu in cross_fmus.items():
        assert fmu_platforms(fmu)[0] == HOST and platform in fmu_platforms(fmu)
        with zipfile.ZipFile(fmu) as archive, tempfile.TemporaryDirectory() as folder:
            binary = Path(archive.extract(f"binaries/{platform}/{model}{expected.suffix}", folder))
            libraries = binary_formats.read_libraries(binary)
            assert [library.format for library in libraries] == [expected.library_format] * len(libraries)
            assert tuple(library.architecture for library in libraries) == expected.architectures
            for library in libraries:
                assert set(functions) <= library.exports, f"{model} {platform} {library.architecture}"
                assert {name.lower() for name in library.needed} <= expected.system_libraries, library.needed
            assert binary_problems(expected, binary, functions) == []
            if platform == "darwin64":
                assert [library.signed for library in libraries] == [False, True]   # arm64 code must be signed
            # The same file taken for another platform, or asked for a function it lacks, is refused.
            other = PLATFORMS["win64" if platform != "win64" else "linux64"]
            assert any("format" in problem for problem in binary_problems(other, binary, functions))
            assert binary_problems(expected, binary, (*functions, "fmi2SetTime")) == [
                f"{library.architecture}: does not export fmi2SetTime" for library in libraries]


def test_universal_dylib_holds_both_slices_at_their_page_boundaries(cross_fmus, tmp_path):
    needs("darwin64")
    with zipfile.ZipFile(cross_fmus["Pump"]) as archive:
        data = archive.read("binaries/darwin64/Pump.dylib")
    slices = binary_formats.universal_slices(data)
    assert [offset % 4096 for offset, _ in slices] == [0, 0] and slices[1][0] % 16384 == 0
    thin = []
    for index, (offset, size) in enumerate(slices):
        thin.append(tmp_path / f"slice{index}")
        thin[-1].write_bytes(data[offset:offset + size])
    binary_formats.write_universal(thin, tmp_path / "again.dylib")
    assert (tmp_path / "again.dylib").read_bytes() == data
    lipo = shutil.which("llvm-lipo") or shutil.which("llvm-lipo-14")
    if lipo:   # LLVM's lipo, where it is installed, writes the same file
        subprocess.run([lipo, "-create", *map(str, thin), "-output", str(tmp_path / "lipo.dylib")], check=True)
        assert (tmp_path / "lipo.dylib").read_bytes() == data


def test_a_missing_cross_compiler_is_named_with_what_to_install_before_anything_is_built(tmp_path, capsys,
                                                                                        monkeypatch):
    only_cc = tmp_path / "bin"
    only_cc.mkdir()
    compiler = shutil.which(os.environ.get("CC", "cc"))
    if compiler is None:
        pytest.skip("needs a C compiler 'cc'")
    (only_cc / "cc").symlink_to(compiler)
    monkeypatch.setenv("PATH", str(only_cc))
    monkeypatch.delenv("CC", raising=False)
    assert cli.main(["build", "--native", "--platforms", "linux64,aarch64-linux", "--out", str(tmp_path)]) == 1
    assert ("cannot build the native FMUs for aarch64-linux (64-bit ARM Linux, glibc): the C compiler "
            "aarch64-linux-gnu-gcc is not on PATH; install Debian's aarch64 cross compiler: apt-get install "
            "gcc-aarch64-linux-gnu libc6-dev-arm64-cross") in capsys.readouterr().err
    assert not (tmp_path / NATIVE_FOLDER).exists()
    assert cli.main(["build", "--native", "--platforms", "win32,solaris", "--out", str(tmp_path)]) == 2
    assert ("--platforms 'win32,solaris': unknown platform 'win32', 'solaris'; accepted: 'all' or a comma-separated "
            "list of linux64, win64, aarch64-linux, darwin64") in capsys.readouterr().err


# -- running the win64 and aarch64-linux binaries -------------------------------------------

def _compile_host(command: list[str], source: Path, target: Path, *flags: str) -> Path:
    built = subprocess.run([*command, "-std=c11", "-Wall", "-Wextra", "-Werror", "-O1", "-I", str(FMPY_HEADERS),
                            "-o", str(target), str(source), *flags], capture_output=True, text=True)
    assert built.returncode == 0, built.stderr
    return target


def build_hosts(source: Path, folder: Path) -> dict[str, str]:
    """The C host ``source`` built for each platform whose compiler is here: platform -> program."""
    compiler = shutil.which(os.environ.get("CC", "cc"))
    if compiler is None:
        pytest.skip("needs a C compiler 'cc' for the linux64 host")
    found = {HOST: str(_compile_host([compiler], source, folder / "host", "-D_POSIX_C_SOURCE=200809L", "-ldl"))}
    if BUILDABLE["win64"] is None:
        (win64,) = compiler_commands(PLATFORMS["win64"])
        found["win64"] = str(_compile_host(win64[1], source, folder / "host.exe", "-D__USE_MINGW_ANSI_STDIO=1"))
    if BUILDABLE["aarch64-linux"] is None:
        (aarch64,) = compiler_commands(PLATFORMS["aarch64-linux"])
        found["aarch64-linux"] = str(_compile_host(aarch64[1], source, folder / "host_aarch64",
                                                   "-D_POSIX_C_SOURCE=200809L", "-ldl"))
    return found


@pytest.fixture(scope="module")
def hosts(tmp_path_factory) -> dict[str, str]:
    """tests/c_host/hookload_host.c built for each platform whose compiler is here."""
    return build_hosts(HOST_SOURCE, tmp_path_factory.mktemp("hosts"))


def runner(platform: str, hosts, request) -> tuple[list[str], dict[str, str]]:
    """The command that runs the host of ``platform`` and its environment; skipped with what
    to install."""
    needs(platform)
    if platform == "win64":
        wine, environment = request.getfixturevalue("wine_environment")
        return [wine, hosts["win64"]], environment
    qemu = shutil.which("qemu-aarch64")
    if qemu is None or not QEMU_LIBRARIES.is_dir():
        pytest.skip("needs qemu-user and the arm64 C library to run the aarch64-linux binaries: "
                    "apt-get install qemu-user libc6-arm64-cross")
    return [qemu, "-L", str(QEMU_LIBRARIES), hosts["aarch64-linux"]], {"PATH": os.defpath}


def run_host(command: list[str], environment, unzipped, model: str, strings: dict[str, bytes]):
    """The host's run; its output goes through files, not pipes, which Wine's background
    processes would hold open after the host has exited."""
    folder, description = unzipped[model]
    references = {v.name: v.valueReference for v in description.modelVariables}
    outputs = [v.valueReference for v in description.modelVariables
               if v.causality == "output" and v.type in ("Real", "Float64")]
    arguments = [*command, "--every-step", str(folder.resolve()), model, description.guid,
                 str(references[INPUTS[model]]) if model in INPUTS else "-", ",".join(map(str, outputs)),
                 repr(BLOCK_VELOCITY), repr(STEP_S), str(STEPS),
                 *(f"{references[name]}={value.hex()}" for name, value in strings.items())]
    with tempfile.TemporaryFile() as stdout, tempfile.TemporaryFile() as stderr:
        done = subprocess.run(arguments, stdin=subprocess.DEVNULL, stdout=stdout, stderr=stderr, env=environment,
                              timeout=120)
        stdout.seek(0)
        stderr.seek(0)
        return subprocess.CompletedProcess(arguments, done.returncode, stdout.read(), stderr.read())


def trace(result: subprocess.CompletedProcess) -> np.ndarray:
    assert result.returncode == 0, f"exit status {result.returncode}; stderr:\n{result.stderr.decode()}"
    return np.array([[float(value) for value in line.split()[1:]] for line in result.stdout.decode().splitlines()])


@pytest.mark.parametrize("platform", ["win64", "aarch64-linux"])
@pytest.mark.parametrize("model", MODELS)
def test_binary_runs_under_emulation_bit_for_bit_as_linux64(cross_unzipped, hosts, request, platform, model):
    command, environment = runner(platform, hosts, request)
    expected = trace(run_host([hosts[HOST]], {"PATH": os.defpath}, cross_unzipped, model, STRINGS[model]))
    got = trace(run_host(command, environment, cross_unzipped, model, STRINGS[model]))
    assert got.shape == expected.shape == (STEPS, expected.shape[1])
    difference = np.abs(got - expected).max()
    print(f"{model} {platform}: {STEPS} steps x {expected.shape[1] - 1} outputs, largest difference {difference}")
    assert np.array_equal(got, expected)
    assert np.ptp(expected[:, 1]) > 0.0


@pytest.mark.parametrize("platform", ["win64", "aarch64-linux"])
def test_bad_parameter_message_is_the_linux64_one(cross_unzipped, hosts, request, platform):
    command, environment = runner(platform, hosts, request)
    strings = {"position_table": b"0,0;%s%n"}
    expected = run_host([hosts[HOST]], {"PATH": os.defpath}, cross_unzipped, "BlockMotion", strings)
    got = run_host(command, environment, cross_unzipped, "BlockMotion", strings)
    assert got.returncode == expected.returncode == 1
    message = ("[error] BlockMotion: BlockMotion 'BlockMotion': parameter 'position_table' = '0,0;%s%n' is malformed: "
               "row 2 '%s%n' does not have the form 'time,position'")
    assert message in expected.stderr.decode()
    assert got.stderr.decode().replace("\r\n", "\n") == expected.stderr.decode()


@pytest.mark.parametrize("platform", ["win64", "aarch64-linux"])
def test_hook_load_in_a_deviated_well_is_within_the_c_libraries_rounding_of_linux64(cross_unzipped, hosts,
                                                                                     request, platform):
    """The C libraries' hypot (and, on Windows, sin, cos, pow and log1p) round some arguments to
    the other neighbouring double than glibc on x86-64 does; the string's dynamics carry those
    last bits on, so this trace is bounded, not bit for bit."""
    command, environment = runner(platform, hosts, request)
    strings = {**STRINGS["HookLoad"], "survey": SURVEY}
    expected = trace(run_host([hosts[HOST]], {"PATH": os.defpath}, cross_unzipped, "HookLoad", strings))
    got = trace(run_host(command, environment, cross_unzipped, "HookLoad", strings))
    assert np.array_equal(got[:, 0], expected[:, 0])
    relative = np.abs(got - expected).max(axis=0)[1:] / np.maximum(np.abs(expected).max(axis=0)[1:], 1e-300)
    print(f"HookLoad {platform}, deviated well: largest relative difference {relative.max():.3g}")
    assert relative.max() < DEVIATED_WELL_BOUND
    assert np.ptp(expected[:, 1]) > 1.0
