"""The tyre-mode plant linearised: stiff tyres give the benchmark, real tyres move the modes
(Meijaard 2007 Table 2; Adv. Mech. Eng. 2015, doi 10.1177/1687814015622596)."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.components.tyre import TyreParameters
from workbench.core.errors import ModelError
from workbench.linearisation.tyre_stability import (
    TyrePlantLinearisation,
    critical_speed,
    stiff_tyres,
    tyre_modes,
)

BENCHMARK_WEAVE = 4.29238253634111
BENCHMARK_CAPSIZE = 6.02426201538837


@pytest.fixture(scope="module")
def stiff():
    return TyrePlantLinearisation("benchmark", (stiff_tyres(), stiff_tyres()))


def test_stiff_tyres_give_benchmark_eigenvalues(stiff):
    """With very stiff tyres and no relaxation the tyre plant's weave and capsize eigenvalues
    at 4 m/s are the benchmark's (Meijaard 2007 Table 2: 0.41325 +- 3.07911 i, -1.42944)."""
    modes = tyre_modes(stiff, 4.0)
    assert modes.weave.real == pytest.approx(0.41325331521125, abs=2e-3)
    assert modes.weave.imag == pytest.approx(3.07910818603206, abs=2e-3)
    assert modes.capsize == pytest.approx(-1.42944427361326, abs=2e-3)


def test_stiff_tyres_weave_and_capsize_speeds(stiff):
    """The issue's check, weave speed within 1 % of the rolling benchmark (4.2924 m/s): the
    tyre plant gives 4.2926 m/s (0.004 % above) and capsize 6.0243 m/s (docs/road_plant.md)."""
    weave = critical_speed(stiff, "weave", 3.0, 6.0, tolerance=1e-6)
    assert weave == pytest.approx(4.2926, abs=1e-4)
    assert 100.0 * (weave - BENCHMARK_WEAVE) / BENCHMARK_WEAVE == pytest.approx(0.004,
                                                                               abs=0.001)
    assert critical_speed(stiff, "capsize", 5.0, 8.0, tolerance=1e-6) == pytest.approx(
        6.0243, abs=1e-4)


def test_realistic_tyres_move_weave_up_and_stabilise_capsize():
    """The paper's tyres (C_alpha 10.9 F_z per rad, camber 1 F_z per rad, relaxation 0.25 m,
    twisting 0.01 m F_z per rad): the weave needs more speed to stabilise (less stable), and
    capsize does not go unstable up to 15 m/s; without the twisting torque capsize comes back
    (below the benchmark's speed), so the twisting torque is what stabilises it."""
    realistic = TyrePlantLinearisation("benchmark", (TyreParameters(), TyreParameters()))
    assert critical_speed(realistic, "weave", 3.0, 8.0) == pytest.approx(4.95, abs=0.01)
    assert tyre_modes(realistic, 15.0).capsize < 0
    with pytest.raises(ModelError, match="capsize"):
        critical_speed(realistic, "capsize", 4.0, 15.0)
    no_twist = TyreParameters(twisting_stiffness_per_load=0.0)
    plain = TyrePlantLinearisation("benchmark", (no_twist, no_twist))
    assert critical_speed(plain, "weave", 3.0, 8.0) == pytest.approx(4.20, abs=0.01)
    assert critical_speed(plain, "capsize", 4.0, 15.0) == pytest.approx(5.38, abs=0.01)


def test_tyre_stability_on_given_tyres_is_the_named_sets_and_follows_a_change():
    """``tyre_stability(..., tyres=(rear, front))`` (a scenario's tyres, the browser's tyre
    sweep): the stiff pair given as parameters gives the "stiff" set's eigenvalues bit for
    bit, the paper's pair the "model" set's; a stiffer cornering tyre (12 F_z per rad for
    the paper's 10.9) moves the tyre weave eigenvalue; a malformed pair is one ModelError."""
    from workbench.linearisation.tyre_stability import tyre_stability

    speeds = np.array([3.0, 5.0, 7.0])
    named = tyre_stability("benchmark", speeds, tyres="stiff")
    given = tyre_stability("benchmark", speeds, tyres=(stiff_tyres(), stiff_tyres()))
    assert given.tyres == "given" and named.tyres == "stiff"
    assert np.array_equal(given.tyre_weave, named.tyre_weave)
    assert np.array_equal(given.tyre_capsize, named.tyre_capsize)
    model = tyre_stability("benchmark", speeds)
    paper = tyre_stability("benchmark", speeds, tyres=(TyreParameters(), TyreParameters()))
    assert np.array_equal(paper.tyre_weave, model.tyre_weave)
    stiffer = TyreParameters(cornering_stiffness_per_load=12.0)
    changed = tyre_stability("benchmark", speeds, tyres=(stiffer, stiffer))
    assert np.min(np.abs(changed.tyre_weave - model.tyre_weave)) > 1e-3
    with pytest.raises(ModelError, match="field 'tyres'"):
        tyre_stability("benchmark", speeds, tyres=(stiffer,))


@pytest.mark.slow
def test_paper59_on_stiff_and_on_the_papers_tyres():
    """docs/road_plant.md: for ``paper59`` the rolling model's weave and capsize speeds
    (5.53 / 9.88 m/s) are the stiff tyre plant's too; on the paper's tyres the weave speed
    rises to 6.74 m/s and capsize stays stable (to 15 m/s)."""
    import workbench

    rolling = workbench.eigen(workbench.load_model("paper59"), [5.0])
    assert rolling.weave_speed == pytest.approx(5.53, abs=0.01)
    assert rolling.capsize_speed == pytest.approx(9.88, abs=0.01)
    stiff = TyrePlantLinearisation("paper59", (stiff_tyres(), stiff_tyres()))
    assert critical_speed(stiff, "weave", 4.0, 7.0) == pytest.approx(5.53, abs=0.01)
    assert critical_speed(stiff, "capsize", 8.0, 12.0) == pytest.approx(9.88, abs=0.01)
    paper = TyrePlantLinearisation("paper59", (TyreParameters(), TyreParameters()))
    assert critical_speed(paper, "weave", 4.0, 9.0) == pytest.approx(6.74, abs=0.01)
    with pytest.raises(ModelError, match="capsize"):
        critical_speed(paper, "capsize", 4.0, 15.0)


@pytest.mark.slow
@pytest.mark.parametrize("name, speed", [("road59", 3.0), ("benchmark", 16.0)])
def test_path_follower_stable_on_tyres(name, speed):
    """The path follower (designed on the rolling model) keeps the tyre plant stable in
    closed loop where tighter weights let the tyres' ~11 Hz steer mode grow (integral
    frozen for the linearisation): every eigenvalue off the cyclic zeros has Re < 0."""
    import workbench
    from workbench.control.controllers import BalanceController, PathFollower, Track
    from workbench.course.builders import straight_track

    model = workbench.load_model(name)
    follower = PathFollower(BalanceController(model.benchmark),
                            Track(straight_track(5000.0)), integral_limit=0.0)
    lin = TyrePlantLinearisation(model, (TyreParameters(), TyreParameters()),
                                 controller=follower)
    eig = lin.eigenvalues(speed)
    assert eig.real.max() < 1e-3  # the cyclic coordinates give zeros to ~1e-5


def test_tyre_stability_command_reports_both_models(capsys, tmp_path):
    """``workbench tyre-stability``: stiff tyres give the rolling model's weave and capsize
    speeds (Meijaard 2007: 4.2924, 6.0243 m/s) to 0.01 %; the paper's tyres raise the weave
    speed above 4.9 m/s and no capsize speed is found to 12 m/s; the plot is written; bad
    speeds and tyre sets are refused with the field named."""
    import json

    from workbench.cli.main import main

    assert main(["tyre-stability", "benchmark", "--tyres", "stiff", "--speeds", "3:8:0.5",
                 "--json"]) == 0
    stiff = json.loads(capsys.readouterr().out)
    assert stiff["rolling"]["weave_speed"] == pytest.approx(BENCHMARK_WEAVE, rel=1e-9)
    assert stiff["tyre"]["weave_speed"] == pytest.approx(BENCHMARK_WEAVE, rel=1e-4)
    assert stiff["tyre"]["capsize_speed"] == pytest.approx(BENCHMARK_CAPSIZE, rel=1e-4)
    assert len(stiff["tyre_weave_real"]) == len(stiff["speeds"]) == 11
    plot = tmp_path / "tyres.png"
    assert main(["tyre-stability", "--speeds", "3:12:1", "--json", "--plot", str(plot)]) == 0
    paper = json.loads(capsys.readouterr().out)
    assert paper["tyres"] == "model" and paper["tyre"]["weave_speed"] > 4.9
    assert paper["tyre"]["capsize_speed"] is None and all(c < 0 for c in paper["tyre_capsize"])
    assert plot.stat().st_size > 10_000
    assert main(["tyre-stability", "--speeds", "0:5:1"]) == 2
    assert "field 'speeds'" in capsys.readouterr().err
    assert main(["tyre-stability", "--tyres", "soft"]) == 2
