"""`manip sweep`, `manip path`, `manip design`: results, stores, resumption, errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from manipulability import sweep
from manipulability.cli import main
from manipulability.studies.results import SweepSpec, open_study, run_sweep

AXES = ["--axis", "vx=-0.6:0.6:9", "--axis", "vy=0.3:2.4:12"]


def test_sweep_grid_outputs_and_unreachable_points(tmp_path, capsys):
    out = tmp_path / "map.csv"
    assert main(["sweep", "five-bar", *AXES, "--output", str(out), "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["points"] == 108 and 0 < doc["reachable"] < 108
    rows = out.read_text().splitlines()
    assert rows[0] == "vx,vy,isotropy,condition_number,is_singular,reachable,error"
    assert any(",false,unreachable" in r for r in rows[1:])
    res = run_sweep(SweepSpec("five-bar", "task", {"vx": (-0.6, 0.6, 9), "vy": (0.3, 2.4, 12)}))
    ds = res.to_xarray()
    assert ds["isotropy"].dims == ("vx", "vy") and ds.sizes == {"vx": 9, "vy": 12}
    np.testing.assert_array_equal(ds["vy"].values, np.linspace(0.3, 2.4, 12))
    assert int(ds["reachable"].sum()) == doc["reachable"]
    df = res.to_dataframe()
    assert list(df.columns)[:2] == ["vx", "vy"] and len(df) == 108
    pytest.importorskip("zarr")
    import xarray as xr

    res.save(tmp_path / "map.zarr")
    back = xr.open_zarr(tmp_path / "map.zarr", consolidated=False)
    np.testing.assert_array_equal(back["isotropy"].values, ds["isotropy"].values)
    pytest.importorskip("pyarrow")
    res.save(tmp_path / "map.parquet")


def test_interrupted_sweep_resumes_identically_and_on_a_local_cluster(tmp_path, monkeypatch):
    spec = SweepSpec("five-bar", "task", {"vx": (-0.5, 0.5, 10), "vy": (0.9, 1.9, 12)})
    full = run_sweep(spec, chunk=16)
    # kill after 3 chunks: the builder is interrupted on the fourth call
    real = sweep.MechanismBuilder.__call__
    calls = {"n": 0}

    def flaky(self, points):
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt
        return real(self, points)

    monkeypatch.setattr(sweep.MechanismBuilder, "__call__", flaky)
    store = tmp_path / "store"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, chunk=16, store=store)
    monkeypatch.setattr(sweep.MechanismBuilder, "__call__", real)
    assert len(list(store.glob("chunk-*.npz"))) == 3
    with pytest.raises(Exception, match="unfinished"):
        open_study(store)
    again = run_sweep(spec, chunk=16, store=store)
    assert again.loaded_chunks == 3 and again.computed_chunks == 5
    for k in full.values:
        np.testing.assert_array_equal(again.values[k], full.values[k])
    np.testing.assert_array_equal(open_study(store).values["isotropy"], full.values["isotropy"])
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        par = run_sweep(spec, chunk=16, scheduler="dask", client=client)
    for k in full.values:
        np.testing.assert_array_equal(par.values[k], full.values[k])


def test_sweep_plot_and_sample(tmp_path, capsys):
    png = tmp_path / "m.png"
    assert main(["sweep", "five-bar", *AXES, "--plot", str(png)]) == 0
    assert png.stat().st_size > 10_000 and "map_gci" in capsys.readouterr().out
    assert main(["sweep", "gough-stewart-6-6", "--sample", "sobol", "-n", "16", "--axis",
                 "vx=-0.1:0.1", "--axis", "vz=0.9:1.1", "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out)["reachable"] == 16


@pytest.mark.parametrize("argv, message", [
    (["sweep", "five-bar", "--axis", "wz=0:1:3"], "unknown axis 'wz'"),
    (["sweep", "five-bar", "--axis", "vx=0:1:x"], "NAME=LOW:HIGH:N"),
    (["sweep", "3rpr-fig7"], "dedicated formulation"),
    (["sweep", "five-bar", "--indices", "beauty"], "unknown index 'beauty'"),
    (["sweep", "five-bar", "--output", "x.xlsx"], "cannot tell the format"),
    (["sweep", "five-bar", "--axis", "vx=0:1:3", "--plot", "m.png"], "two or three"),
    (["path", "five-bar"], "--waypoints or --trajectory"),
    (["path", "five-bar", "--waypoints", "0,1,2;1,2,3"], "need 2 components"),
    (["design", "six-bar", "--disc", "0,1,0.2"], "unknown design family"),
    (["design", "five-bar"], "--disc"),
])
def test_user_mistakes_are_one_line_exit_2(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_path_and_design_commands(tmp_path, capsys):
    q0 = "2.3138,-2.5121,0.8278,2.5121"   # elbows (-1, +1) at (0, 0.5)
    png = tmp_path / "p.png"
    assert main(["path", "five-bar", "--waypoints", "0,0.5; 0,1.0", f"--q0={q0}", "--samples",
                 "21", "--tol", "1e-9", "--plot", str(png), "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    (e,) = doc["events"]
    assert e["kind"] == "crossing" and abs(e["point"][1] - np.sqrt(0.51)) < 1e-9
    assert png.stat().st_size > 10_000
    assert main(["design", "five-bar", "--free", "distal", "--disc", "0,1.3,0.2",
                 "--maxiter", "5", "--popsize", "5", "--format", "json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["optimum"]) == {"distal"} and 0 < doc["value"] <= 1
