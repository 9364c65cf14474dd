"""The hook-load FMU runs in a Python host where the project is not installed: it ships its physics."""
import subprocess
import sys
import sysconfig
import textwrap


def test_hook_load_fmu_runs_without_the_project_installed(built_fmus, tmp_path):
    script = textwrap.dedent(f"""
        import sys
        sys.path.append({sysconfig.get_paths()["purelib"]!r})   # numpy and fmpy, but no .pth files
        for name in ("hookload_physics", "fmu_base", "hookload"):
            try:
                __import__(name)
            except ImportError:
                pass
            else:
                raise SystemExit(name + " is importable: the test proves nothing")
        from fmpy import simulate_fmu
        result = simulate_fmu({str(built_fmus["HookLoad"])!r}, stop_time=2.0, output_interval=0.01,
                              start_values={{"block_velocity": 0.12}})
        print(result["hook_load"][-1])
    """)
    done = subprocess.run([sys.executable, "-S", "-c", script], capture_output=True, text=True, timeout=120,
                          cwd=tmp_path)
    assert done.returncode == 0, done.stderr + done.stdout
    assert float(done.stdout.split()[-1]) > 50.0
