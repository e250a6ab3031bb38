"""Nonlinear runs of the plant against the benchmark's published behaviour."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

from workbench import load_model
from workbench.plant import build_plant
from workbench.reduced.whipple import linear_matrices
from workbench.scenario.scenario import Scenario
from workbench.scenario.simulation import run, simulate


def peak(frame, start: float, stop: float, column: str = "roll") -> float:
    window = frame[(frame["t"] >= start) & (frame["t"] < stop)]
    return float(np.max(np.abs(window[column])))


SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


@pytest.fixture(scope="module")
def figure_4():
    """Meijaard 2007 Fig. 4 as shipped in ``scenarios/benchmark_fig4.toml``: 4.6 m/s, roll
    rate 0.5 rad/s, accurate stepper, 5 s."""
    return run(Scenario.from_toml(SCENARIOS / "benchmark_fig4.toml"))


def linear_roll(speed: float, roll_rate: float, t: np.ndarray) -> np.ndarray:
    """Roll of the linearised benchmark (Meijaard 2007 eq. 2: M q'' + v C1 q' + (g K0 +
    v^2 K2) q = 0) released upright with ``roll_rate``, by the matrix exponential."""
    m = linear_matrices(load_model("benchmark").benchmark)
    stiffness = m.g * m.K0 + speed**2 * m.K2
    a = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-np.linalg.solve(m.M, stiffness), -np.linalg.solve(m.M, speed * m.C1)]])
    start = np.array([0.0, 0.0, roll_rate, 0.0])
    return np.array([(expm(a * time) @ start)[0] for time in t])


def test_figure_4_stays_up_and_the_weave_decays(figure_4):
    """Meijaard 2007 Fig. 4: above the weave speed (4.29 m/s) the bicycle stays up and its
    roll oscillation decays: the largest roll in the last 1.5 s is 0.244 of that in the
    first 1.5 s (to 0.005; docs/plant.md). The linearised bicycle released the same way
    (weave -0.378 +- 3.873 i, capsize -0.621 at 4.6 m/s) gives 0.287: the first roll peak,
    0.116 rad, is large enough for the nonlinear terms to speed the decay."""
    frame = figure_4.frame
    assert figure_4.status == "finished"
    first, last = peak(frame, 0.0, 1.5), peak(frame, 3.5, 5.0)
    assert first == pytest.approx(0.1158, abs=5e-4)
    assert last / first == pytest.approx(0.244, abs=0.005)
    t = frame["t"].to_numpy()
    roll = np.abs(linear_roll(4.6, 0.5, t))
    linear_ratio = roll[(t >= 3.5) & (t < 5.0)].max() / roll[t < 1.5].max()
    assert linear_ratio == pytest.approx(0.287, abs=0.005)


def test_figure_4_energy_drift_meets_the_iftomm_criterion(figure_4):
    """IFToMM uncontrolled-bicycle criterion: 100 |E - E0| / E0 < 1e-3 over the run (no
    dissipation in the Whipple model). The accurate stepper (DOP853, rtol 1e-10) does far
    better: under 1e-11 % over the 5 s (docs/plant.md; measured 6.5e-12 %)."""
    energy = figure_4.frame["kinetic_energy"] + figure_4.frame["potential_energy"]
    drift = 100.0 * np.max(np.abs(energy - energy.iloc[0])) / energy.iloc[0]
    assert drift < 1e-11


@pytest.mark.slow
def test_road59_with_its_rider_conserves_energy_with_the_crank_turning():
    """road59 with its rider fused and the crank on its own joint, geared to the rear wheel
    (paper §3.4), released at 5 m/s with a 0.5 rad/s roll rate, accurate stepper: the energy
    drifts by less than 1e-11 % over 2 s (docs/plant.md)."""
    result = simulate("road59", speed=5.0, roll_rate=0.5, duration=2.0, dt=0.01,
                      stepper="accurate")
    frame = result.frame
    assert result.status == "finished" and frame["crank_rate"].abs().min() > 1.0
    energy = frame["kinetic_energy"] + frame["potential_energy"]
    assert 100.0 * np.max(np.abs(energy - energy.iloc[0])) / energy.iloc[0] < 1e-11


def test_figure_4_forward_speed_gains_the_lateral_energy(figure_4):
    """Energy conservation moves the decaying weave's energy into forward motion: the final
    speed matches Meijaard 2007 Fig. 4's rise from 4.6 to about 4.62 m/s."""
    speed = figure_4.frame["speed"]
    assert 4.61 < speed.iloc[-1] < 4.64


def test_fast_stepper_follows_the_accurate_one(figure_4):
    """The fast stepper at 1 ms tracks the accurate roll history to 2 mrad over 3 s."""
    fast = simulate("benchmark", speed=4.6, roll_rate=0.5, duration=3.0, dt=0.001,
                    stepper="fast", sample_interval=0.01)
    accurate = figure_4.frame[figure_4.frame["t"] <= 3.0 + 1e-9]
    roll_fast = np.interp(accurate["t"], fast.frame["t"], fast.frame["roll"])
    assert np.max(np.abs(roll_fast - accurate["roll"])) < 2e-3


def test_below_the_weave_speed_the_same_release_falls():
    """``scenarios/benchmark_slow_fall.toml``: at 3 m/s, below the weave speed, the weave is
    unstable (eigenvalue 1.71 +- 2.32 i, Meijaard 2007 Table 2) and the release grows into a
    fall that ends the run cleanly, at 1.79 s of the scenario's 10."""
    result = run(Scenario.from_toml(SCENARIOS / "benchmark_slow_fall.toml"))
    assert result.status == "fallen"
    assert "roll" in result.reason
    assert result.frame["t"].iloc[-1] == pytest.approx(1.787, abs=0.01)


def test_a_10_newton_push_at_5_mps_dies_away():
    """``scenarios/benchmark_push.toml``, paper §7.2: at 5 m/s (self-stable) a 10 N lateral
    push for 0.1 s at the rear frame disturbs the bicycle (0.2 deg of roll), and the
    disturbance dies away (weave -0.78 +- 4.46 i, capsize -0.32 1/s): in the run's last
    second roll and roll rate are under a tenth of their peaks (measured 0.06)."""
    result = run(Scenario.from_toml(SCENARIOS / "benchmark_push.toml"))
    frame = result.frame
    assert result.status == "finished"
    disturbed = peak(frame, 0.5, 3.0)
    assert np.degrees(disturbed) == pytest.approx(0.206, abs=0.005)
    assert peak(frame, 7.0, 8.0) < 0.1 * disturbed
    assert peak(frame, 7.0, 8.0, "roll_rate") < 0.1 * peak(frame, 0.5, 3.0, "roll_rate")


@pytest.mark.parametrize("model", ["road59", "benchmark"])
def test_crank_work_equals_the_energy_gained(model):
    """Transmission (paper §3.4): with a constant crank torque on flat ground and no drag,
    the mechanical energy gained equals the crank work tau * (crank angle turned) to 1e-3
    (road59: crank spindle on its own joint geared to the rear wheel; benchmark: an ideal
    massless crank). Crank and wheel rates stay in the gear ratio."""
    plant = build_plant(model, stepper="accurate", dt=0.01)
    plant.reset(speed=6.0)
    torque = 30.0
    energy0 = plant.kinetic_energy() + plant.potential_energy()
    angle0 = plant.crank_angle
    for _ in range(150):
        plant.apply_joint_torque("crank", torque)
        plant.step()
        assert plant.crank_rate * plant.gear_ratio == pytest.approx(plant.rear_wheel_rate,
                                                                    rel=1e-9)
    assert plant.status == "running"
    work = torque * (plant.crank_angle - angle0)
    gained = plant.kinetic_energy() + plant.potential_energy() - energy0
    assert work > 100.0
    assert gained == pytest.approx(work, rel=1e-3)
    assert plant.speed > 6.5


def test_gear_ratio_can_change_between_steps():
    """A gear change between steps takes effect at once: crank and wheel rates then keep the
    new ratio (fast stepper, road59 with its crank joint)."""
    plant = build_plant("road59", stepper="fast", dt=0.001)
    plant.reset(speed=6.0)
    plant.step(50)
    assert plant.rear_wheel_rate == pytest.approx(2.5 * plant.crank_rate, rel=1e-9)
    plant.set_gear_ratio(3.5)
    plant.step(50)
    assert plant.rear_wheel_rate == pytest.approx(3.5 * plant.crank_rate, rel=1e-9)
    assert plant.status == "running"


def test_stiff_frame_flex_conserves_energy_and_approaches_the_rigid_bicycle():
    """Frame flex (paper §3.2) as a spring about x in the steering joint: undamped, the
    accurate stepper conserves energy (to 1e-8 relative); stiff, it moves like the rigid
    benchmark (roll within 5 mrad after 0.6 s) with a small flex angle."""
    base = load_model("benchmark")
    flexible = dataclasses.replace(base, sections={"flex": {"frame_stiffness": 2e4,
                                                            "frame_damping": 0.0}})
    runs = {}
    for name, model in (("rigid", base), ("flex", flexible)):
        plant = build_plant(model, stepper="accurate", dt=0.01)
        plant.reset(speed=4.6, roll_rate=0.5)
        energy0 = plant.kinetic_energy() + plant.potential_energy()
        plant.step(60)
        energy = plant.kinetic_energy() + plant.potential_energy()
        runs[name] = (plant, abs(energy - energy0) / energy0)
    plant, drift = runs["flex"]
    assert "frame_flex" in plant.dof
    assert drift < 1e-8
    assert abs(plant.roll - runs["rigid"][0].roll) < 5e-3
    assert 0.0 < abs(plant.skeleton.getPosition(plant.dof["frame_flex"])) < 1e-2


def test_small_motions_are_the_linear_modes_of_table_2():
    """A small release (roll rate 0.01 rad/s at 5 m/s) of the nonlinear plant is a sum of the
    four linear modes of Meijaard 2007 Table 2 at 5 m/s (weave -0.775 +- 4.465 i, capsize
    -0.323, castering -14.08): fitting their amplitudes leaves a residual below 2e-4 of the
    motion, the size of the neglected quadratic terms."""
    result = simulate("benchmark", speed=5.0, roll_rate=0.01, duration=5.0, dt=0.01,
                      stepper="accurate")
    t = result.frame["t"].to_numpy()
    weave, weave_frequency = -0.77534188219585, 4.46486771378823
    basis = np.stack([np.exp(weave * t) * np.cos(weave_frequency * t),
                      np.exp(weave * t) * np.sin(weave_frequency * t),
                      np.exp(-0.32286642900409 * t), np.exp(-14.07838969279820 * t)], axis=1)
    for column in ("roll", "steer"):
        motion = result.frame[column].to_numpy()
        amplitudes = np.linalg.lstsq(basis, motion, rcond=None)[0]
        residual = np.max(np.abs(basis @ amplitudes - motion)) / np.max(np.abs(motion))
        assert residual < 2e-4, (column, residual)


def test_accurate_stepper_does_not_depend_on_the_output_step():
    """The accurate stepper keeps one DOP853 integration across steps while the forces do
    not change and restarts it where they do: the same run (Fig. 4 release with a 0.1 s
    steer-torque pulse) at dt = 1 ms and 10 ms ends in the same state to 1e-8."""
    from workbench.loads.timed import JointTorque

    ends = []
    for dt in (0.001, 0.01):
        plant = build_plant("benchmark", stepper="accurate", dt=dt)
        plant.reset(speed=4.6, roll_rate=0.5)
        plant.add_load(JointTorque("steer", 0.5, start_s=0.5, duration_s=0.1))
        plant.step(int(round(1.0 / dt)))
        ends.append(np.array([plant.roll, plant.steer, plant.roll_rate, plant.steer_rate,
                              plant.speed, *plant.position]))
    assert np.max(np.abs(ends[0] - ends[1])) < 1e-8
