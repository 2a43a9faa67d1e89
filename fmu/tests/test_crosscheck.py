"""`make fmu-crosscheck` (fmu/crosscheck.py): the FMI 2.0 FMUs laid out as the FMI Cross-Check rules
ask, FMPy's copy of the rules' validation finding no problem, and two importers passing. The checks
are shown to fail on a reference that is off, a column the FMU does not have and a late result."""
import shutil
import sys

import pytest

from conftest import BUILD, ROOT

sys.path.insert(0, str(ROOT / "fmu"))
import crosscheck  # noqa: E402

from fmpy.cross_check.validate_vendor_repo import validate_test_fmu  # noqa: E402

STOP = 0.05
# FMPy 0.3.32's band check imports scipy.ndimage.filters, deprecated since SciPy 1.8
pytestmark = pytest.mark.filterwarnings("ignore:Please import:DeprecationWarning")


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    out = tmp_path_factory.mktemp("xc") / "crosscheck"
    assert crosscheck.main(["--build", str(BUILD), "--out", str(out), "--stop-time", str(STOP)]) == 0
    return out


def test_every_model_is_laid_out_and_passes_both_importers(tree):
    models = sorted(p.relative_to(tree / "fmus" / "2.0") for p in (tree / "fmus" / "2.0").glob("*/linux64/flexarm/*/*"))
    assert [str(m.parts[0]) + "/" + m.parts[-1] for m in models] == ["cs/ClosedLoop", "cs/Controller", "cs/LinkClosedLoop", "cs/LinkPlant", "cs/Plant",
                                                                       "me/Plant"]
    for m in models:
        d = tree / "fmus" / "2.0" / m
        name = m.parts[-1]
        assert {p.name for p in d.iterdir()} >= {f"{name}.fmu", f"{name}_ref.csv", f"{name}_ref.opt", "README.md"}
        assert (d / f"{name}_in.csv").exists() == ("ClosedLoop" not in name)  # a closed loop has no inputs
        assert validate_test_fmu(str(d)) == []
        for importer in ("FMPy", "fmusim"):
            (r,) = (tree / "results" / "2.0" / m.parts[0] / "linux64" / importer).glob(f"*/flexarm/*/{name}")
            assert (r / "passed").exists() and not (r / "failed").exists(), (r / "README.md").read_text()


def test_the_checks_fail_on_a_reference_that_is_off(tree, tmp_path):
    """A reference 1e-9 off in one column is within the rules' band but not within 1e-12: failed."""
    src = tree / "fmus" / "2.0" / "cs" / "linux64" / "flexarm"
    (version,) = [p.name for p in src.iterdir()]
    work = tmp_path / "fmus" / "2.0" / "cs" / "linux64" / "flexarm" / version / "Plant"
    shutil.copytree(src / version / "Plant", work)
    ref = crosscheck.read_csv(work / "Plant_ref.csv")
    result = {n: list(v) for n, v in ref.items()}
    ok, detail = crosscheck.check_result(tmp_path, "cs", "Plant", work, ["q"], "Self", "1", version, result)
    assert ok, detail
    ref["q"] = [x + 1e-9 for x in ref["q"]]
    crosscheck.write_csv(work / "Plant_ref.csv", ref)
    ok, detail = crosscheck.check_result(tmp_path, "cs", "Plant", work, ["q"], "Self", "1", version, result)
    assert not ok and "NOT within 1e-12 in q" in detail
    rd = tmp_path / "results" / "2.0" / "cs" / "linux64" / "Self" / "1" / "flexarm" / version / "Plant"
    assert (rd / "failed").exists() and not (rd / "passed").exists()
    # a result that ends before StopTime fails the rules' own check
    short = {n: v[:-5] for n, v in result.items()}
    ok, detail = crosscheck.check_result(tmp_path, "cs", "Plant", work, [], "Self", "1", version, short)
    assert not ok and "before the stop time" in detail
    # a reference column the FMU does not have fails the layout check
    ref["no_such_variable"] = ref["q"]
    crosscheck.write_csv(work / "Plant_ref.csv", ref)
    assert any("no_such_variable" in p for p in validate_test_fmu(str(work)))


def test_a_stop_time_whose_files_would_break_the_size_rule_is_refused(capsys):
    with pytest.raises(SystemExit) as e:
        crosscheck.main(["--build", str(BUILD), "--out", "unused", "--stop-time", "3"])
    assert e.value.code == 2 and "--stop-time: must be a whole multiple of 0.0005 s in (0, 2]" in capsys.readouterr().err
