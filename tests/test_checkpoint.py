"""Issue 3: HDF5 checkpoints, exact restart, atomic writes, history.csv, guard checkpoints."""
import glob
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest

import warpsph as ws
from warpsph import cases
from warpsph.checkpoint import read_checkpoint, write_checkpoint
from warpsph.errors import InputError
from warpsph.io import read_history

BAR = cases.get("iron_bar")


@pytest.fixture(scope="module")
def bar_run(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("bar") / "run")
    return BAR.run(out=out, resolution=8, checkpoint_every=50, keep_checkpoints=True)


@pytest.mark.parametrize("integrator", ["kdk", "rk4"])
def test_restart_is_bitwise_identical(tmp_path, integrator):
    """A run restarted from step k ends bitwise identical to the uninterrupted run (CPU)."""
    a = str(tmp_path / "a")
    full = BAR.run(out=a, resolution=8, integrator=integrator, checkpoint_every=40, keep_checkpoints=True)
    b = str(tmp_path / "b")
    shutil.copytree(a, b)                                   # the interrupted run's directory
    mid = sorted(glob.glob(os.path.join(b, "checkpoints", "step_*.h5")))[2]       # step 120
    again = BAR.run(restart=mid)                            # in place: frames after step 120 are rewritten
    A = read_checkpoint(os.path.join(a, "checkpoints", "checkpoint.h5"))
    B = read_checkpoint(os.path.join(b, "checkpoints", "checkpoint.h5"))
    assert A["attrs"]["step"] == B["attrs"]["step"] == full.summary["steps"] == again.summary["steps"]
    for k in A["state"]:
        np.testing.assert_array_equal(A["state"][k], B["state"][k], err_msg=k)
    ha, hb = read_history(os.path.join(a, "history.csv")), read_history(os.path.join(b, "history.csv"))
    for k in ha:
        np.testing.assert_array_equal(ha[k], hb[k], err_msg=k)
    assert again.summary["metrics"]["length_ratio"] == full.summary["metrics"]["length_ratio"]


def test_checkpoint_layout_plain_h5py(bar_run):
    path = os.path.join(bar_run.out_dir, "checkpoints", "checkpoint.h5")
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == "warpsph-checkpoint" and f.attrs["case"] == "iron_bar"
        for key in ("version", "step", "time", "dt", "precision", "parameters", "scene", "units"):
            assert key in f.attrs
        x = f["state/F/x"][()]
        assert x.shape == (bar_run.sim.n, 3)
        assert f["state/t"][0] == pytest.approx(f.attrs["time"])
        assert "kinetic_energy" in f["history"]
        # F/x is stored as on the device, relative to the internal origin (the centre of the initial bounding
        # box); with the position_origin attribute a reader gets the positions the run's final snapshot gives
        origin = f.attrs["position_origin"]
        assert origin.shape == (3,) and origin[1] != 0.0
        np.testing.assert_array_equal(x + origin, bar_run.snapshot["x"])


def test_atomic_write_keeps_previous_checkpoint(bar_run, tmp_path, monkeypatch):
    path = str(tmp_path / "ck.h5")
    write_checkpoint(path, bar_run.sim, "iron_bar", {"resolution": 8}, bar_run.history, [], 3)
    before = read_checkpoint(path)["attrs"]["step"]
    real = h5py.Group.create_dataset
    calls = {"n": 0}

    def failing(self, *a, **k):
        calls["n"] += 1
        if calls["n"] > 5:
            raise OSError("disk full (simulated)")
        return real(self, *a, **k)
    monkeypatch.setattr(h5py.Group, "create_dataset", failing)
    with pytest.raises(OSError):
        write_checkpoint(path, bar_run.sim, "iron_bar", {}, bar_run.history, [], 4)
    monkeypatch.undo()
    ck = read_checkpoint(path)                           # the previous checkpoint still loads
    assert ck["attrs"]["step"] == before and ck["attrs"]["output_index"] == 3
    assert os.listdir(tmp_path) == ["ck.h5"]             # no temporary file left behind


def test_history_csv(bar_run):
    h = read_history(os.path.join(bar_run.out_dir, "history.csv"))
    for col in ("time", "dt", "kinetic_energy", "internal_energy", "potential_energy", "total_energy",
                "energy_error", "momentum_x", "momentum_y", "momentum_z", "bar_length", "footprint_diameter"):
        assert col in h
    assert len(h["time"]) == len(bar_run.history) == len(bar_run.frames)


def test_restart_rejects_other_case_and_version(bar_run, tmp_path):
    path = os.path.join(bar_run.out_dir, "checkpoints", "checkpoint.h5")
    ec = cases.get("elastic_collision")
    with pytest.raises(InputError, match="checkpoint of case 'iron_bar'"):
        ec.run(out=str(tmp_path / "x"), restart=path)
    old = str(tmp_path / "old.h5")
    shutil.copyfile(path, old)
    with h5py.File(old, "a") as f:
        f.attrs["version"] = "0.0.1"
    with pytest.raises(InputError, match="incompatible"):
        BAR.run(out=str(tmp_path / "y"), restart=old)
    r = subprocess.run([sys.executable, "-m", "warpsph.cases", "elastic_collision", "--restart", path, "--out",
                        str(tmp_path / "z"), "--quiet"], capture_output=True, text=True)
    assert r.returncode == 2 and "checkpoint of case 'iron_bar'" in r.stderr and "Traceback" not in r.stderr


def test_broken_run_exits_3_with_checkpoint(tmp_path):
    """dt forced 10x over the Courant limit: exit code 3, the quantity named, a readable checkpoint of
    the last good state and a frame of it."""
    out = tmp_path / "broken"
    r = subprocess.run([sys.executable, "-m", "warpsph.cases", "iron_bar", "--resolution", "8", "--set", "dt=8e-7",
                        "--out", str(out), "--quiet"], capture_output=True, text=True)
    assert r.returncode == 3, r.stderr
    assert "Courant limit" in r.stderr and "Traceback" not in r.stderr
    ck = read_checkpoint(str(out / "checkpoints" / "checkpoint.h5"))
    assert np.all(np.isfinite(ck["state"]["F/x"]))
    assert len(glob.glob(str(out / "frames" / "*.vtu"))) >= 1


def test_symmetric_tensors_stored_as_six_components_and_old_3x3_checkpoints_load():
    """S, dS (and R) are stored as six components; host views are 3x3 and symmetric; the arrays of a
    checkpoint written with full 3x3 tensors (before 0.2) load to the same device state bit for bit."""
    from warpsph.kernels.fields import unpack_sym
    from warpsph.solver import Simulation
    sim = Simulation(cases.get("iron_bar").scene(resolution=6, geometry="plane"), device="cpu")
    sim.advance_to(2e-6)
    snap = sim.snapshot()
    assert snap["S"].shape == (sim.n, 3, 3) and np.array_equal(snap["S"], np.swapaxes(snap["S"], 1, 2))
    assert np.abs(snap["S"]).max() > 0
    now = sim.state.host_arrays()
    assert now["F/S"].shape == (sim.n, 6)
    old = dict(now, **{k: unpack_sym(now[k]) for k in ("F/S", "Rt/dS")})
    sim.state.load_arrays(old)
    for k, v in sim.state.host_arrays().items():
        np.testing.assert_array_equal(v, now[k], err_msg=k)


def test_restart_with_another_formulation_warns(tmp_path):
    """A checkpoint written with the former (r, z) default (pair_energy = symmetric), restarted through the API with
    a scene of the current default: the run continues and says so in summary.json's warnings."""
    bar = cases.get("iron_bar")
    a = ws.run(bar.scene(resolution=6, pair_energy="symmetric"), out=str(tmp_path / "a"), t_end=4e-6, frames=2,
               quiet=True, write_frames=False)
    assert a.summary["pair_energy"] == "symmetric" and not a.summary["warnings"]
    b = ws.run(bar.scene(resolution=6), out=str(tmp_path / "b"), t_end=8e-6, frames=2, quiet=True,
               write_frames=False, restart=str(tmp_path / "a" / "checkpoints" / "checkpoint.h5"))
    print(b.summary["warnings"])
    assert b.summary["pair_energy"] == "consistent" and b.summary["pair_weights"] == "volume"
    assert any("pair_energy = 'symmetric'" in w for w in b.summary["warnings"])
    assert any("pair_weights = 'mass'" in w for w in b.summary["warnings"])
