"""The trace in the formats users reach for: units of every column, Result.to_pandas() and
to_xarray(), Parquet traces (flexarm run --format parquet, Result.write_parquet) read back by
analyze and report."""

from __future__ import annotations

import json
import pathlib
import sys

import numpy as np
import pytest

import flexarm
from flexarm.cli import main
from flexarm.rundir import RunFolderError, read_run
from flexarm.units import column_unit

SCENARIOS = sorted(pathlib.Path(__file__).resolve().parents[2].glob("spec/scenarios/**/*.toml"))

#: Options that add columns, for each plant kind.
OPTION_CASES = [
    ("benchmark", {"actuator.max_torque": 0.6, "controller.sample_period": 1e-3, "controller.delay_samples": 1,
                   "sensing.link_noise": 1e-4, "disturbance.link_constant": 0.2}),
    ("benchmark", {"adaptation.stiffness": "estimate", "actuator.max_torque": 0.6}),
    ("benchmark", {"controller.inner_loop": "backstepping"}),
    ("quanser_flexible_link", {"actuator.max_torque": 0.6, "link.payload": "estimate", "link.strain_gain": 0.1,
                               "link.shaper": "zv", "link.design_modes": 1, "sensing.link_noise": 1e-4,
                               "controller.sample_period": 1e-3, "disturbance.link_constant": 0.2}),
    ("link_on_elastic_joint", {"sensing.link_noise": 1e-4, "controller.sample_period": 1e-3,
                               "disturbance.link_constant": 0.2, "actuator.max_torque": 0.6}),
]
ARM_OPTIONS = ("two_link_planar", {"actuator.max_torque": 5.0, "sensing.link_noise": 1e-4,
                                   "controller.sample_period": 1e-3, "disturbance.link_constant": 0.2})


def _cases():
    cases = [pytest.param(str(p), {}, id=p.stem) for p in SCENARIOS]
    cases += [pytest.param(n, o, id=f"{n}+{'+'.join(k.split('.')[1] for k in o)}") for n, o in OPTION_CASES]
    arm = pytest.mark.skipif(not flexarm.arm.available, reason="built without Pinocchio")
    cases.append(pytest.param(*ARM_OPTIONS, id="two_link_planar+options", marks=arm))
    return cases


@pytest.mark.parametrize("scenario,overrides", _cases())
def test_every_column_has_its_unit_in_pandas_and_xarray(scenario, overrides):
    sc = flexarm.load_scenario(scenario, {"sim.t_final": 0.01, **overrides})
    if sc.plant.kind == "flexible_joint" and not flexarm.arm.available:
        pytest.skip("built without Pinocchio")
    r = flexarm.simulate(sc)
    assert [c for c in r.columns if column_unit(c) is None] == []
    assert r.units["t"] == "s" and r.units[next(c for c in r.columns if c.startswith("q"))] == "rad"

    df = r.to_pandas()
    assert df.index.name == "t" and list(df.columns) == [c for c in r.columns if c != "t"]
    np.testing.assert_array_equal(df.index.to_numpy(), r.t)
    assert df.attrs["units"] == r.units
    for c in df.columns:
        np.testing.assert_array_equal(df[c].to_numpy(), r.columns[c])

    ds = r.to_xarray()
    assert list(ds.coords) == ["t"] and ds["t"].attrs["units"] == "s"
    assert list(ds.data_vars) == list(df.columns)
    for c in ds.data_vars:
        assert ds[c].dims == ("t",) and ds[c].attrs["units"] == r.units[c]
        np.testing.assert_array_equal(ds[c].to_numpy(), r.columns[c])


def test_units_of_named_columns():
    assert column_unit("J_hat") == "kg·m²" and column_unit("b_hat") == "N·m·s/rad"
    assert column_unit("elastic_torque_3") == "N·m" and column_unit("q_dot_measured_2") == "rad/s"
    assert column_unit("mcy_hat_2") == "kg·m" and column_unit("Izz_hat_7") == "kg·m²"
    assert column_unit("b_hat_1") == "N·m·s/rad"
    assert column_unit("eta_dot_2") == "m·kg^0.5/s" and column_unit("tip_deflection") == "m"
    assert column_unit("no_such_signal") is None and column_unit("q_0") is None


def test_a_missing_optional_dependency_is_one_clear_error(monkeypatch):
    r = flexarm.simulate(sim__t_final=0.01)
    for module, call in (("pandas", r.to_pandas), ("xarray", r.to_xarray)):
        monkeypatch.setitem(sys.modules, module, None)  # import fails as if not installed
        with pytest.raises(ImportError, match=rf"needs {module}, which is not installed \(pip install {module}"):
            call()


def test_run_format_parquet_is_read_by_analyze_and_report(tmp_path, capsys):
    pq = pytest.importorskip("pyarrow.parquet")
    out = tmp_path / "run"
    assert main(["run", "--set", "sim.t_final=0.3", "--format", "parquet", "--out", str(out), "--no-plots"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["scenario.json", "scenario.toml", "summary.json", "trace.parquet"]
    ref = flexarm.simulate(sim__t_final=0.3)
    table = pq.read_table(out / "trace.parquet")
    assert table.column_names == list(ref.columns)
    assert json.loads(table.schema.metadata[b"flexarm.units"]) == ref.units
    assert table.schema.field("motor_torque").metadata == {b"unit": "N·m".encode()}
    for c in ref.columns:
        np.testing.assert_array_equal(table.column(c).to_numpy(), ref.columns[c])  # float64, exactly

    back, _, _ = read_run(out)
    assert list(back.columns) == list(ref.columns)
    np.testing.assert_array_equal(back.table(), ref.table())
    capsys.readouterr()
    assert main(["analyze", str(out), "--t0", "0.1", "--window", "0.1"]) == 0  # report reads it with read_run too
    err = capsys.readouterr().err
    assert "Traceback" not in err and "error" not in err


def test_write_parquet_from_python_and_a_folder_with_both_traces_is_refused(tmp_path):
    pytest.importorskip("pyarrow")
    r = flexarm.simulate(sim__t_final=0.05)
    out = tmp_path / "run"
    assert main(["run", "--set", "sim.t_final=0.05", "--out", str(out), "--no-plots"]) == 0
    r.write_parquet(out / "trace.parquet")
    with pytest.raises(RunFolderError, match="holds both trace.csv and trace.parquet"):
        read_run(out)
    (out / "trace.csv").unlink()
    back, _, _ = read_run(out)
    np.testing.assert_array_equal(back.table(), r.table())


def test_a_parquet_trace_of_text_is_refused_naming_the_column(tmp_path):
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    out = tmp_path / "run"
    assert main(["run", "--set", "sim.t_final=0.05", "--format", "parquet", "--out", str(out), "--no-plots"]) == 0
    table = pq.read_table(out / "trace.parquet")
    pq.write_table(table.set_column(1, "q", pa.array(["x"] * len(table))), out / "trace.parquet")
    with pytest.raises(RunFolderError, match=r"trace.parquet: q: must be a column of numbers"):
        read_run(out)
    (out / "trace.parquet").write_bytes(b"not parquet")
    with pytest.raises(RunFolderError, match=r"trace.parquet: is not a Parquet trace"):
        read_run(out)
    (out / "trace.parquet").rename(tmp_path / "elsewhere.parquet")
    (out / "trace.parquet").symlink_to(tmp_path / "elsewhere.parquet")
    with pytest.raises(RunFolderError, match=r"trace.parquet: is a symbolic link"):
        read_run(out)


def test_format_parquet_without_pyarrow_exits_1_before_it_simulates(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    out = tmp_path / "run"
    assert main(["run", "--set", "sim.t_final=0.05", "--format", "parquet", "--out", str(out), "--no-plots"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--format parquet needs pyarrow" in err and "nothing written" in err
    assert not out.exists()
