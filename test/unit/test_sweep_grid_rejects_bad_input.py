"""The sweep's points from the command line: ``--grid NAME=a:b:n`` (linear), ``a:b:n:log``,
``v1,v2``; ``--random NAME=a:b`` / ``a:b:log`` / ``v1,v2`` with --samples and --seed.  Good
specs give the values they say; bad ones (an unknown parameter, an empty range, a
non-finite or out-of-range value, a malformed range, a parameter given twice, a random part
without samples) raise SweepError with the reason, and ``sweep`` exits 2 with it, before any
run."""

import numpy as np
import pytest

from ddarm_idic.analysis.sweep import (
    MAX_POINTS,
    SweepError,
    grid_values,
    random_spec,
    sweep_points,
)
from ddarm_idic.cli import sweep as cli


def test_good_grids():
    assert grid_values("Kd=300:6000:4") == ("Kd", [300.0, 2200.0, 4100.0, 6000.0])
    name, values = grid_values("wall_stiffness=2e4:2e6:3:log")
    assert name == "wall_stiffness" and np.allclose(values, [2e4, 2e5, 2e6], rtol=1e-12)
    assert grid_values("alpha=0.5, 0.8,1") == ("alpha", [0.5, 0.8, 1.0])
    assert grid_values("latency_compensation=true,false") == ("latency_compensation", [True, False])
    assert grid_values("controller_law=idic,projected_osc")[1] == ["idic", "projected_osc"]
    assert grid_values("command_delay=0.004:0.004:1") == ("command_delay", [0.004])


def test_points_are_the_product_then_the_draws():
    points = sweep_points([grid_values("Kd=1,2"), grid_values("alpha=0.5,1")])
    assert points == [{"Kd": 1.0, "alpha": 0.5}, {"Kd": 1.0, "alpha": 1.0},
                      {"Kd": 2.0, "alpha": 0.5}, {"Kd": 2.0, "alpha": 1.0}]
    random = [random_spec("command_delay=0:0.004"), random_spec("Bd=10:100:log")]
    drawn = sweep_points([grid_values("Kd=1,2")], random, samples=3, seed=7)
    assert len(drawn) == 6 and [p["Kd"] for p in drawn] == [1.0] * 3 + [2.0] * 3
    assert all(0.0 <= p["command_delay"] <= 0.004 and 10.0 <= p["Bd"] <= 100.0 for p in drawn)
    assert drawn == sweep_points([grid_values("Kd=1,2")], random, samples=3, seed=7)
    assert drawn != sweep_points([grid_values("Kd=1,2")], random, samples=3, seed=8)


@pytest.mark.parametrize("spec, reason", [
    ("Kx=1,2", "unknown parameter 'Kx'"),
    ("Kd", "expected NAME=VALUES"),
    ("Kd=", "empty range"),
    ("Kd=1:2:0", "empty range"),
    ("Kd=1,,2", "an empty value"),
    ("Kd=1:2", "a:b:n"),
    ("Kd=1:2:3:lin", "a:b:n"),
    ("Kd=1:2:x", "must be an integer"),
    ("Kd=5:5:3", "from 5 to itself"),
    ("Kd=nan,900", "not a finite number"),
    ("Kd=300:inf:3", "not a finite number"),
    ("Kd=-1,900", "outside (0, 1e+09]"),
    ("Kd=0:900:3:log", "positive ends"),
    ("command_delay=-1:1:3:log", "positive ends"),
    ("alpha=0.5,1.5", "outside (0, 1]"),
    ("alpha=0:1:3", "outside (0, 1]"),
    ("Bd=abc", "not a number"),
    ("Kd=900,900", "repeated"),
    ("latency_compensation=maybe", "not a boolean"),
    ("latency_compensation=0:1:2", "takes a list"),
    ("controller_law=pid", "not one of"),
])
def test_bad_grid(spec, reason):
    with pytest.raises(SweepError, match=reason.replace("(", r"\(").replace("+", r"\+")):
        grid_values(spec)


@pytest.mark.parametrize("spec, reason", [
    ("Kd=5:5", "empty range"), ("Kd=6:5", "empty range"), ("Kd=1:nan", "finite"),
    ("alpha=0.5:2", "outside"), ("Kd=1:2:3", "a:b or a:b:log"),
])
def test_bad_random(spec, reason):
    with pytest.raises(SweepError, match=reason):
        random_spec(spec)


def test_bad_combinations():
    with pytest.raises(SweepError, match="more than once"):
        sweep_points([grid_values("Kd=1,2"), grid_values("Kd=3,4")])
    with pytest.raises(SweepError, match="--samples"):
        sweep_points([], [random_spec("Kd=1:2")], samples=0)
    with pytest.raises(SweepError, match="no points"):
        sweep_points([])
    with pytest.raises(SweepError, match=f"more than {MAX_POINTS}"):
        sweep_points([grid_values("Kd=1:2:1000"), grid_values("Bd=1:2:1000")])


@pytest.mark.parametrize("argv, reason", [
    (["--grid", "Kx=1,2"], "unknown parameter 'Kx'"),
    (["--grid", "Kd=1:2:0"], "empty range"),
    (["--grid", "alpha=nan"], "not a finite number"),
    (["--grid", "control_rate=300"], "not a whole number of steps"),
    (["--grid", "Kd=1,2", "--set", "Kd=3"], "both --set and swept"),
    (["--set", "beta_N=-1", "--grid", "Kd=1"], "outside"),
    (["--grid", "Kd=1", "--workers", "0"], "--workers must be at least 1"),
    (["--grid", "Kd=1", "--params-file", "/nonexistent.yaml"], "does not exist"),
])
def test_sweep_exits_2_with_the_reason(tmp_path, capsys, argv, reason):
    engine = [] if "--workers" in argv else ["--serial"]
    assert cli.main(["--out", str(tmp_path / "out"), *engine, *argv]) == 2
    assert reason in capsys.readouterr().err
    assert not (tmp_path / "out" / "runs.csv").exists()
