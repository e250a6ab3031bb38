"""The pedalling rider in the DART plant: power, cadence and gears, rocking, lean (issue 5)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from workbench.components.drag import AerodynamicLoad
from workbench.control.controllers import BalanceController
from workbench.linearisation.upright import plant_linear_matrices
from workbench.loads.pedalling_rider import LEG_SEGMENTS, LegMotion, PedallingRider, UpperBodyLean
from workbench.model.ensemble import ensemble_mass_properties
from workbench.model.files import load_model
from workbench.plant import build_plant
from workbench.reduced.whipple import linear_matrices
from workbench.rider.body import RiderParameters, rider_bodies

DT = 0.002


@dataclass(frozen=True)
class GradeRoad:
    """A constant gradient G along +x: z = G x."""

    gradient: float

    def height(self, x: float, y: float) -> float:
        return self.gradient * x

    def slope(self, x: float, y: float) -> tuple[float, float]:
        return self.gradient, 0.0


@pytest.fixture(scope="module")
def road59():
    return load_model("road59")


def _ride(model, *, seconds: float, speed: float, road=None, lean: bool | None = None,
          power: float = 300.0) -> tuple[np.ndarray, PedallingRider]:
    plant = build_plant(model, dt=DT, road=road)
    rider = PedallingRider(model, power)
    loads = [BalanceController(model.benchmark), AerodynamicLoad(), rider]
    if lean is not None:
        loads.append(UpperBodyLean(model, enabled=lean))
    for load in loads:
        plant.add_load(load)
    plant.reset(speed=speed)
    rows = []
    for _ in range(int(round(seconds / DT))):
        plant.step(1)
        assert plant.status == "running", plant.status_reason
        rows.append((plant.time, plant.roll, plant.steer, rider.cadence_rpm, rider.work))
    return np.array(rows), rider


@pytest.mark.parametrize("posture", ["drops", "aero"])
def test_rider_on_bicycle_lumped_equals_plant_linearisation(posture: str) -> None:
    """Issue 5: the rider-on-bicycle lumped into benchmark form and the plant's own
    linearisation (the rider held in its riding pose) agree to 3e-9 (docs/rider.md; measured
    2.9e-9 on the drops, 1.7e-9 aero), for the postures besides the hoods (which the plant's
    own tests cover)."""
    model = load_model("road59", rider=RiderParameters(1.76, 70.0, posture))
    lumped = linear_matrices(model.benchmark)
    plant = plant_linear_matrices(model)
    for name in ("M", "C1", "K0", "K2"):
        reference = getattr(lumped, name)
        error = np.max(np.abs(getattr(plant, name) - reference)) / np.max(np.abs(reference))
        assert error < 3e-9, (name, error)


def test_moving_legs_start_from_the_fused_pose(road59) -> None:
    """The legs the load moves start where the plant fused them (crank angle zero), and their
    centres of mass return after a revolution."""
    legs = LegMotion(road59)
    fused = {body.name: body for body in road59.bodies if body.name in LEG_SEGMENTS}
    for k, name in enumerate(LEG_SEGMENTS):
        np.testing.assert_allclose(legs.reference[k], fused[name].com, atol=1e-12)
    np.testing.assert_allclose(legs.at(2 * math.pi - 1e-9)[0], legs.at(0.0)[0], atol=1e-6)
    at_quarter = ensemble_mass_properties(rider_bodies(road59.rider, road59.fit, math.pi / 2))
    moved = legs.at(math.pi / 2)[0]
    others = [b for b in rider_bodies(road59.rider, road59.fit, math.pi / 2)
              if b.name not in LEG_SEGMENTS]
    total = sum(b.mass for b in others) + legs.masses.sum()
    com = (sum(b.mass * b.com for b in others) + legs.masses @ moved) / total
    np.testing.assert_allclose(com, at_quarter.com, atol=1e-9)


@pytest.mark.slow
def test_flat_300_w_in_the_plant_cadence_power_and_shifts(road59) -> None:
    """Issue 5 in the DART plant: from the paper's rolling start (8 m/s) at 300 W on a flat
    road, the pedal forces drive the cranks (mean pedal power 300 W to 2 %), cadence emerges
    and the shifter keeps it within 85-95 rpm (issue 5's statement) from the first step: the
    starting gear puts it in the band and every shift is made at or before the band's edge,
    into the band; the shifts are recorded. docs/rider.md: 39x16 -> 39x15 at 0.9 s, 53x19 at
    3.3 s, 53x17 at 7.3 s (a step as wide as the band itself), mean pedal power 301 W."""
    frame, rider = _ride(road59, seconds=9.0, speed=8.0)
    time, cadence, work = frame[:, 0], frame[:, 3], frame[:, 4]
    assert 85.0 <= cadence.min() and cadence.max() <= 95.0
    events = rider.shifter.events
    assert [(str(e.from_gear), str(e.to_gear)) for e in events] == [
        ("39x16", "39x15"), ("39x15", "53x19"), ("53x19", "53x17")]
    assert [e.time for e in events] == pytest.approx([0.9, 3.3, 7.3], abs=0.1)
    assert work[-1] / time[-1] == pytest.approx(301.0, abs=1.0)


@pytest.mark.slow
def test_nine_percent_climb_in_the_plant_stays_above_70_rpm(road59) -> None:
    """Issue 5: on a 9 % climb at 300 W the cadence stays at or above 70 rpm (paper §4.4: its
    course gave 70-115 rpm), the shifter going down the gears ahead of the band's bottom: to
    39x28 in the 7 s, the cadence within 84.9-95.1 rpm (docs/rider.md)."""
    frame, rider = _ride(road59, seconds=7.0, speed=6.0, road=GradeRoad(0.09))
    cadence = frame[:, 3]
    assert cadence.min() >= 70.0
    assert cadence.min() == pytest.approx(84.9, abs=0.1)
    assert cadence.max() == pytest.approx(95.1, abs=0.1)
    assert str(rider.shifter.gear) == "39x28"
    assert rider.shifter.events and all(e.to_gear.ratio < e.from_gear.ratio
                                        for e in rider.shifter.events)


@pytest.mark.slow
def test_pedalling_rocks_the_bicycle_and_the_lean_reduces_it(road59) -> None:
    """Issue 5 / paper §4.3, as ``scripts/rider_rocking.py`` rides it (300 W from a steady
    10.4 m/s, 10 s, amplitudes over the last 8 s): the pedal forces rock the bicycle at the
    pedalling frequency (the roll spectrum peaks there: 1.5 Hz at 90 rpm), by 0.59 deg of roll
    and 0.73 deg of steer; the upper-body lean controller halves the roll (0.29 deg) and cuts
    the steer to a third (0.25 deg) with about 3.4 deg of lean (docs/rider.md)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "scripts" / "rider_rocking.py"
    spec = importlib.util.spec_from_file_location("rider_rocking", path)
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    measured = {}
    for lean in (False, True):
        frame = script.ride(road59, lean)
        window = frame[frame[:, 0] > 2.0]
        cadence_hz = window[:, 4].mean() / 60.0
        spectrum = np.abs(np.fft.rfft(window[:, 1] - window[:, 1].mean()))
        frequencies = np.fft.rfftfreq(len(window), script.DT)
        band = (frequencies > 0.5) & (frequencies < 5.0)
        measured[lean] = (frequencies[band][np.argmax(spectrum[band])], cadence_hz,
                          *(math.degrees(script.amplitude(window[:, k], cadence_hz))
                            for k in (1, 2, 3)))
    peak, cadence_hz, roll_free, steer_free, _ = measured[False]
    assert peak == pytest.approx(cadence_hz, abs=0.2)
    assert cadence_hz == pytest.approx(1.5, abs=0.05)
    assert (roll_free, steer_free) == pytest.approx((0.59, 0.73), abs=0.01)
    _, _, roll_lean, steer_lean, lean_angle = measured[True]
    assert (roll_lean, steer_lean) == pytest.approx((0.29, 0.25), abs=0.01)
    assert lean_angle == pytest.approx(3.4, abs=0.1)


def test_pedalling_ride_time_series_has_the_shift_events(road59) -> None:
    """The ride's time series marks each shift on its step, with the gear changing there
    (from the first step on: the rider picks the starting gear on it, the row before it is
    the initial state)."""
    from workbench.experiments.pedalling_rides import RIDE_COLUMNS, pedalling_ride
    result = pedalling_ride(road59, 300.0, seconds=2.5, speed=8.0)
    assert set(RIDE_COLUMNS) <= set(result.frame.columns) and result.status == "finished"
    frame = result.frame.iloc[1:]
    shifts = frame.index[frame["shift"]]
    assert len(shifts) >= 1
    for index in shifts:
        assert frame["gear"][index] != frame["gear"][index - 1]
    assert (frame["gear"] != frame["gear"].shift()).iloc[1:].sum() == len(shifts)


def test_lean_kinematics_derivatives() -> None:
    """The leaning segments' centres c(phi) = o + Rx(phi)(c0 - o) and the derivatives the
    d'Alembert forces use agree with central differences."""
    model = load_model("road59")
    lean = UpperBodyLean(model)
    h = 1e-5
    for phi in (-0.05, 0.0, 0.07):
        c, first, second = lean.leaned_centres(phi)
        plus, minus = lean.leaned_centres(phi + h)[0], lean.leaned_centres(phi - h)[0]
        np.testing.assert_allclose(first, (plus - minus) / (2 * h), atol=1e-8)
        np.testing.assert_allclose(second, (plus - 2 * c + minus) / h**2, atol=1e-4)
    assert lean.shift_per_radian > 0.0


def test_drawn_rider_poses_follow_the_crank(road59) -> None:
    """``rider_body_poses`` puts the legs where the linkage has them at the plant's crank
    angle (rotation about y turning each segment's long axis) and the rest where the plant
    has it."""
    from workbench.loads.pedalling_rider import rider_body_poses
    plant = build_plant(road59, dt=DT)
    rider = PedallingRider(road59, 200.0)
    plant.add_load(rider)
    plant.reset(speed=8.0)
    plant.step(100)
    poses = rider_body_poses(plant, rider)
    expected = {b.name: b for b in rider_bodies(road59.rider, road59.fit, plant.crank_angle)}
    offset = np.asarray(plant.rear_frame_node.getWorldTransform().translation()) \
        - plant.built.nodes["rear_frame"].origin
    rotation = plant.rear_frame_node.getWorldTransform().rotation()
    for name in LEG_SEGMENTS:
        centre, turned = poses[name]
        reference = next(b for b in road59.bodies if b.name == name)
        origin = plant.built.nodes["rear_frame"].origin
        want = offset + origin + rotation @ (expected[name].com - origin)
        np.testing.assert_allclose(centre, want, atol=2e-4)
        inertia = turned @ reference.inertia @ turned.T
        np.testing.assert_allclose(rotation.T @ inertia @ rotation, expected[name].inertia,
                                   atol=2e-3 * np.max(np.abs(reference.inertia)))
