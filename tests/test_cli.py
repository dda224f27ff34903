"""The CLI contract: --list, --params, and bad input -> one line on stderr, exit 2, nothing written."""
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "warpsph.cases", *args], capture_output=True, text=True,
                          cwd=cwd or ROOT, timeout=300)


def test_list():
    r = cli("--list")
    assert r.returncode == 0
    assert "elastic_collision" in r.stdout
    for line in r.stdout.strip().splitlines():
        assert len(line.split(None, 1)) == 2          # name + one-line description


def test_params():
    r = cli("elastic_collision", "--params")
    assert r.returncode == 0
    assert "velocity" in r.stdout and "-0.5 .. 0.5" in r.stdout
    for name in ("geometry", "kernel", "integrator", "resolution", "t_end", "precision"):
        assert name in r.stdout


@pytest.mark.parametrize("args,needle", [
    (["no_such_case"], "unknown case 'no_such_case'"),
    (["elastic_collision", "--set", "nonsense=1"], "unknown parameter 'nonsense'"),
    (["elastic_collision", "--set", "velocity=fast"], "velocity = 'fast' is not a number"),
    (["elastic_collision", "--set", "velocity=7"], "velocity = 7.0 is out of range"),
    (["elastic_collision", "--set", "kernel=spline9"], "kernel = 'spline9' is not one of"),
    (["elastic_collision", "--resolution", "2"], "resolution = 2 is out of range"),
    (["elastic_collision", "--t-end", "-1"], "t_end = -1.0 is out of range"),
    (["elastic_collision", "--precision", "fp16"], "precision = 'fp16' is not one of"),
    (["elastic_collision", "--set", "velocity"], "is not of the form NAME=VALUE"),
    (["elastic_collision", "--device", "cuda:7"], "device = 'cuda:7' is not available"),
    # the gravity-regime crater analysis needs g > 0 (before: a traceback after the whole run)
    (["kt_impact", "--resolution", "4", "--set", "planet_gravity=0"], "planet_gravity = 0.0 is out of range"),
])
def test_bad_input(tmp_path, args, needle):
    out = tmp_path / "out"
    r = cli(*args, "--out", str(out), "--quiet")
    assert r.returncode == 2, r.stderr
    assert needle in r.stderr
    assert "Traceback" not in r.stderr
    assert len([ln for ln in r.stderr.splitlines() if ln.startswith("error:")]) == 1
    assert not out.exists()                          # nothing written


def test_unwritable_out_dir(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    r = cli("elastic_collision", "--out", str(blocker / "sub"), "--quiet")
    assert r.returncode == 2
    assert "not writable" in r.stderr or "not a directory" in r.stderr
    assert "Traceback" not in r.stderr


def test_help_explains():
    r = cli("--help")
    assert r.returncode == 0
    for word in ("--set", "--resolution", "--device", "Exit codes"):
        assert word in r.stdout


def test_console_script_entry_point(capsys):
    """pyproject's `warpsph = warpsph.cases.__main__:main`: importable, returns the exit code."""
    import re
    text = open(os.path.join(ROOT, "pyproject.toml")).read()
    mod, fn = re.search(r'warpsph = "([\w.]+):(\w+)"', text).groups()
    import importlib
    main = getattr(importlib.import_module(mod), fn)
    assert main(["--list"]) == 0 and "kt_impact" in capsys.readouterr().out
    assert main(["no_such_case"]) == 2
