"""``hookload --help`` and every subcommand's ``--help`` start without the heavy libraries or the
physics kernel.  Without a C compiler, the commands that need the kernel use the compiled
libraries beside the physics' sources (the ones a wheel ships, or an editable install built);
where there are none of these sources (a checkout whose C files have changed since, or that was
never installed), only those commands refuse, each with one line saying what to install."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from hookload.cli import build_parser
from hookload.linear.analysis import DEFAULT_PEAK_ERROR

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("matplotlib", "pandas", "fmpy", "numpy", "pythonfmu", "hookload_physics.kernel")
SUBCOMMANDS = sorted(build_parser()._subparsers._group_actions[0].choices)
KERNEL_COMMANDS = {
    "build": ["--out", "{tmp}/fmus"],
    "run": ["scenarios/test01_20Hz.toml", "--stop-time", "1", "--fmu-dir", "{tmp}/fmus", "--out", "{tmp}/results"],
    "batch": ["scenarios/test01_20Hz.toml", "--fmu-dir", "{tmp}/fmus", "--out", "{tmp}/results"],
    "reference": ["scenarios/test01_20Hz.toml", "--fmu-dir", "{tmp}/fmus"],
    "validate": ["--fmu-dir", "{tmp}/fmus", "--out", "{tmp}/results"],
    "linearize": ["scenarios/test01_20Hz.toml"],
    "export-ssp": ["scenarios/test01_20Hz.toml", "-o", "{tmp}/test01.ssp", "--fmu-dir", "{tmp}/fmus"],
    "export-fmu": ["scenarios/test01_20Hz.toml", "-o", "{tmp}/test01.fmu", "--fmu-dir", "{tmp}/fmus"],
    "sweep": ["scenarios/test01_20Hz.toml", "--grid", "seed=1,2", "--fmu-dir", "{tmp}/fmus", "--out", "{tmp}/results"],
    "replay": ["scenarios/trips/F-4.toml", "--out", "{tmp}/results"],
    "calibrate": ["scenarios/trips/F-4.toml", "--out", "{tmp}/results"],
    "field": ["--out", "{tmp}/results"],
    "forecast": ["scenarios/trips/F-9.toml", "--out", "{tmp}/results"],
    "diagnose": ["scenarios/trips/F-9.toml", "--out", "{tmp}/results"],
    "monitor": ["scenarios/trips/F-9.toml", "--out", "{tmp}/results"],
}


def test_help_of_every_command_imports_no_heavy_library_nor_the_kernel():
    script = textwrap.dedent(f"""
        import contextlib, io, json, sys
        from hookload.cli import main
        heavy = {{}}
        for argv in [["--help"]] + [[name, "--help"] for name in {SUBCOMMANDS!r}]:
            with contextlib.redirect_stdout(io.StringIO()):
                try:
                    main(argv)
                except SystemExit:
                    pass
            heavy[" ".join(argv)] = [name for name in {HEAVY!r} if name in sys.modules]
        print(json.dumps(heavy))
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    imported = json.loads(done.stdout)
    assert len(imported) == len(SUBCOMMANDS) + 1
    assert imported == {argv: [] for argv in imported}


# The commands that run without the kernel: the variable tables, and the release bundle of FMUs
# already built (it runs their own binaries in fmpy).
NO_KERNEL_COMMANDS = {"variables", "export-release"}


def test_every_command_is_listed_here_as_needing_the_kernel_or_not():
    assert set(KERNEL_COMMANDS) | NO_KERNEL_COMMANDS == set(SUBCOMMANDS)


def test_the_linearize_help_states_the_default_peak_error():
    text = build_parser()._subparsers._group_actions[0].choices["linearize"].format_help()
    assert f"(default: {DEFAULT_PEAK_ERROR})" in " ".join(text.split())


def _without_compiler(code: str, tmp_path: Path, built: bool = False) -> subprocess.CompletedProcess:
    """Run ``code`` (with ``main`` imported) from the repository with CC=/nonexistent, no cc on
    PATH, and the physics package as a copy (ahead on the path) that has no compiled library, or
    if ``built`` the libraries of its sources (as a wheel ships them)."""
    shadow = tmp_path / "packages" / "hookload_physics"
    shutil.copytree(ROOT / "fmu_src" / "hookload_physics", shadow,
                    ignore=shutil.ignore_patterns("*.so", "__pycache__"))
    if built:
        from hookload_physics import drive, kernel
        for library in (kernel.library_path(), drive.library_path()):
            shutil.copyfile(library, shadow / library.name)
    empty = tmp_path / "bin"
    empty.mkdir()
    env = {**os.environ, "CC": "/nonexistent", "PATH": str(empty), "PYTHONPATH": str(shadow.parent)}
    script = "import sys\nimport hookload_physics\n" \
             f"assert hookload_physics.__file__ == {str(shadow / '__init__.py')!r}\n" \
             "from hookload.cli import main\n" + code
    return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300, env=env,
                          cwd=ROOT)


@pytest.mark.parametrize("command", sorted(KERNEL_COMMANDS))
def test_without_a_compiler_a_kernel_command_says_what_to_install(command, tmp_path):
    argv = [command, *(arg.format(tmp=tmp_path) for arg in KERNEL_COMMANDS[command])]
    if command in ("run", "batch", "reference", "validate", "sweep", "replay", "calibrate", "field", "forecast",
                   "diagnose"):
        argv.append("--no-progress")
    done = _without_compiler(f"sys.exit(main({argv!r}))", tmp_path)
    assert done.returncode == 1, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert lines[0].startswith("error: ") and "'/nonexistent'" in lines[0] and "install gcc" in lines[0], lines[0]
    assert not (tmp_path / "fmus").exists() and not (tmp_path / "results").exists()
    assert not list((tmp_path / "packages").rglob("*.so"))


def test_without_a_compiler_a_kernel_command_uses_the_libraries_beside_the_sources(tmp_path):
    done = _without_compiler(f"sys.exit(main({['linearize', 'scenarios/test01_20Hz.toml']!r}))", tmp_path, built=True)
    assert done.returncode == 0, done.stderr
    assert "highest mode of interest" in done.stdout
    assert len(list((tmp_path / "packages").rglob("*.so"))) == 2


def test_without_a_compiler_the_variables_and_every_help_work(tmp_path):
    done = _without_compiler('sys.exit(main(["variables"]))', tmp_path / "variables")
    assert done.returncode == 0, done.stderr
    assert "#### HookLoad.fmu" in done.stdout
    helps = textwrap.dedent(f"""
        codes = []
        for argv in [["--help"]] + [[name, "--help"] for name in {SUBCOMMANDS!r}]:
            try:
                main(argv)
            except SystemExit as done:
                codes.append(done.code)
        print(codes, file=sys.stderr)
    """)
    done = _without_compiler(helps, tmp_path / "helps")
    assert done.returncode == 0 and done.stderr.strip() == str([0] * (len(SUBCOMMANDS) + 1)), done.stderr


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="counts the process's threads in /proc (Linux)")
@pytest.mark.parametrize("given, expected", [(None, "1"), ("2", "2")])
def test_a_command_runs_numpy_with_one_blas_thread_unless_the_user_says_otherwise(given, expected):
    """The fits' linear algebra is of a few parameters: BLAS's threads would only spin beside the C
    solves, so a command sets OPENBLAS_NUM_THREADS to 1 before numpy loads, and keeps a value the
    user set: numpy imported after the command runs with as many threads as that value (OpenBLAS
    takes no more than the machine's cores; the process has no other thread)."""
    env = {key: value for key, value in os.environ.items() if key != "OPENBLAS_NUM_THREADS"}
    if given is not None:
        env["OPENBLAS_NUM_THREADS"] = given
    script = textwrap.dedent("""
        import os, sys
        from hookload.cli import main
        status = main(["forecast", "no-such-trip.toml"])
        import numpy
        threads = next(line.split()[1] for line in open("/proc/self/status") if line.startswith("Threads:"))
        print(status, os.environ.get("OPENBLAS_NUM_THREADS"), threads)
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, cwd=ROOT,
                          timeout=120)
    threads = str(min(int(expected), os.cpu_count() or 1))
    assert done.stdout.split() == ["2", expected, threads], done.stderr
