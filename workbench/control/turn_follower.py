"""Path following designed on the tyre plant linearised about its steady turns (paper §5.1).

``PathFollower`` (``workbench.control.controllers``) designs its LQR on the upright Whipple model; at
the 37 deg of lean that 15 m/s asks in a 30 m bend that model no longer describes the bicycle
(on its tyres, leaned that far, the open-loop plant has an unstable 4 Hz steer-roll mode the
upright model lacks) and the upright design rides a 2 Hz limit cycle through the bend.
``TurnFollower`` instead schedules LQR designs made on the tyre plant itself:

- at every node of a grid in speed v and lateral acceleration a (in g: the steady lean's
  tangent), ``workbench.linearisation.steady_turn`` trims the plant in the steady turn of curvature
  a g / v^2 and linearises it (all of its states: attitude, hub height, steer, velocities,
  tyre lags, and the heading and lateral errors to the path and the integral of the latter);
- each node's LQR (Bryson's rule, ``TURN_WEIGHTS``) gives T = T* - K (x - x*) - preview
  term: the trim's torque fed forward, full-state feedback about the trim, and the optimal
  response to the path's curvature over the next ``PREVIEW_HORIZON`` seconds (its change
  from the node's curvature) - this is what leans the bicycle into a bend before it starts;
- the node torques are blended bilinearly in (v, a) at the current speed and curvature.
  Nodes are designed when first needed (0.05-0.2 s each) and kept for the process
  (``_DESIGN_CACHE``: every follower of the same bicycle, tyres, weights and grid shares
  them, so a second ride never designs again) and on disk (``design_store``: a later
  run of the same code loads them); ``precompute`` designs a whole region of the
  grid up front, for a live run that must not hitch. A node whose steady turn does not
  exist (or whose design fails) is left out of the blend.

On the 2 km course of 30 m bends (``workbench.course.builders.bends_course``) the benchmark
bicycle tracks to 0.03 m RMS at 8 m/s and 0.10 m at 15 m/s, 39 deg of lean
(``tests/experiments/test_road.py``); the upright design reaches 0.41 m at 15 m/s (with hand-tuned
fast-riding weights) and falls with its own.

Like ``PathFollower`` it is a plant load and keeps ``balance.roll_reference`` (the trim's
roll) and ``balance.last_torque`` up to date for the recordings and the lean controller.
Nothing scripts the counter-steer: it comes out of the optimal control of the linear plant.
"""

from __future__ import annotations

import bisect
import hashlib
import math
import pickle
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import expm, solve_continuous_are

from ..core.blas import one_blas_thread
from ..core.errors import ModelError
from ..linearisation.steady_turn import SteadyTurn, TurnLinearisation
from .controllers import BalanceController, Track
from .design_store import MISSING, DesignStore
from .turn_blend import follower_torque, index_array

TURN_SPEEDS = (2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0, 25.0)
"""Speed nodes (m/s) of the schedule; beyond its ends the end designs hold."""
TURN_LATERAL_ACCELERATIONS = tuple(float(a) for a in np.linspace(-1.0, 1.0, 11))
"""Lateral acceleration nodes (in g, positive turning left: the tangent of the steady lean,
up to 45 deg)."""
MAX_DESIGN_CURVATURE = 0.2
"""Largest curvature (1/m, a 5 m radius) a design node is trimmed at; at low speed the
high-lean nodes are taken at this curvature instead."""
TURN_WEIGHTS = {"roll": 0.05, "steer": 0.1, "roll_rate": 0.15, "steer_rate": 0.2,
                "heading_error": 0.1, "lateral_error": 0.1, "lateral_integral": 0.5,
                "steer_torque": 2.0}
"""LQR scales (Bryson's rule: each term costs (x / scale)^2) about the steady turn: roll
0.05 rad, steer 0.1 rad, roll rate 0.15 rad/s, steer rate 0.2 rad/s, heading error 0.1 rad,
lateral error 0.1 m, its integral 0.5 m s, steer torque 2 N m; the other states (pitch,
heave, sideslip, spin rates, tyre lags) are free. The roll-rate scale sets how hard the lean
reverses in an S: at 0.3 rad/s the heavy, tall ``paper59`` overshoots a 74 deg reversal at
15 m/s (to 53 deg), lifts its front wheel and falls; at 0.15 rad/s it rides it. A torque
scale of 5 N m (stiffer feedback on the fast tyre states) is unstable at 5 ms steps."""
PREVIEW_HORIZON = 1.5
"""How far ahead (s) the follower reads the path's curvature."""
PREVIEW_STEP = 0.02
"""Spacing (s) of the preview samples."""


DESIGN_CACHE_BICYCLES = 16
"""How many bicycles (model, tyres, weights, grid) keep their designs in ``_DESIGN_CACHE``."""
_DESIGN_CACHE: dict[str, dict[tuple[int, int], "TurnDesign | None"]] = {}


def _design_key(*parts: Any) -> str | None:
    """A digest of everything a node's design depends on, or None when it cannot be
    pickled (the follower then keeps its designs to itself)."""
    try:
        return hashlib.sha256(pickle.dumps(parts, protocol=5)).hexdigest()
    except (pickle.PicklingError, TypeError, AttributeError):
        return None


def _designs_for(key: str | None) -> dict[tuple[int, int], "TurnDesign | None"]:
    """The shared design table of ``key`` (the oldest bicycle's dropped past
    ``DESIGN_CACHE_BICYCLES``), or a private one."""
    if key is None:
        return {}
    if key not in _DESIGN_CACHE:
        if len(_DESIGN_CACHE) >= DESIGN_CACHE_BICYCLES:
            del _DESIGN_CACHE[next(iter(_DESIGN_CACHE))]
        _DESIGN_CACHE[key] = {}
    return _DESIGN_CACHE[key]


@dataclass(frozen=True)
class TurnDesign:
    """One node's design: state gain ``gain`` and ``trim`` over the extended state, the trim's
    steer torque (N m), the preview gains (N m per 1/m of curvature change, one per preview
    sample) and the steady turn."""

    gain: NDArray[np.float64]
    trim: NDArray[np.float64]
    torque: float
    preview: NDArray[np.float64]
    turn: SteadyTurn


class TurnFollower:
    """Balance and follow ``track`` on the tyre plant with LQR designs about steady turns.

    ``model`` and ``tyres`` (rear, front ``TyreParameters``) describe the plant ridden;
    ``tyre_load`` is its ``TyreContactLoad`` (the follower reads its lag states); ``balance``
    receives the roll reference and the torque for the recordings. ``weights`` override
    ``TURN_WEIGHTS`` by name. The straight-running designs at ``track_start_speed`` (m/s)
    are made at once, so a bicycle the follower cannot ride fails here (``ModelError``)
    rather than on the road.
    """

    def __init__(self, model: Any, tyres: tuple[Any, Any], track: Track, tyre_load: Any,
                 balance: BalanceController, *, weights: dict[str, float] | None = None,
                 preview_horizon: float = PREVIEW_HORIZON, integral_limit: float = 2.0,
                 speeds: tuple[float, ...] = TURN_SPEEDS,
                 lateral_accelerations: tuple[float, ...] = TURN_LATERAL_ACCELERATIONS,
                 track_start_speed: float = 8.0) -> None:
        self.linearisation = TurnLinearisation(model, tyres)
        self.track = track
        self.tyre_load = tyre_load
        self.balance = balance
        self.weights = {**TURN_WEIGHTS, **(weights or {})}
        for name, value in self.weights.items():
            if not (math.isfinite(value) and value > 0.0):
                raise ModelError("an LQR scale must be a positive number", field=name,
                                 value=value)
        self.preview_times = np.arange(0.0, preview_horizon + 0.5 * PREVIEW_STEP,
                                       PREVIEW_STEP)
        self.integral_limit = integral_limit
        self.speeds = np.asarray(speeds, dtype=float)
        self.accelerations = np.asarray(lateral_accelerations, dtype=float)
        if np.any(np.diff(self.speeds) <= 0) or np.any(np.diff(self.accelerations) <= 0):
            raise ModelError("design nodes must increase", field="speeds",
                             value=(speeds, lateral_accelerations))
        self.gravity = float(model.benchmark.g)
        self.integral = 0.0
        self.last = None
        self._blends: dict[tuple[int, ...], tuple[NDArray[np.float64], list[float],
                                                  list[TurnDesign]]] = {}
        self._brackets: dict[tuple[Any, ...], tuple[list[tuple[int, int]],
                                                    NDArray[np.float64], list[float],
                                                    list[float]]] = {}
        self._indices: tuple[Any, ...] | None = None
        """(the plant's dof map, its position and rate joint indices of the reduced state, a
        buffer of it), for ``follower_torque``."""
        self._speed_nodes = tuple(self.speeds.tolist())
        self._acceleration_nodes = tuple(self.accelerations.tolist())
        self._q = self._state_weights()
        key = _design_key(model, tuple(tyres), sorted(self.weights.items()),
                          self.preview_times.tolist(), self._speed_nodes,
                          self._acceleration_nodes)
        self._designs = _designs_for(key)
        self._store = DesignStore(key)
        """The designs kept on disk between runs (``design_store``)."""
        self.scheduled(float(np.clip(track_start_speed, self.speeds[0], self.speeds[-1])),
                       0.0)

    def _state_weights(self) -> tuple[NDArray[np.float64], float]:
        """Q (diagonal) over the extended state and R, from the scales."""
        lin = self.linearisation
        s = lin.slices()
        size = lin.size + 3
        q = np.zeros(size)
        w = self.weights
        q[0] = 1.0 / w["roll"] ** 2
        q[s["joints"].start + lin.position_joints.index("steer")] = 1.0 / w["steer"] ** 2
        q[s["omega"].start] = 1.0 / w["roll_rate"] ** 2
        q[s["rates"].start + lin.rate_joints.index("steer")] = 1.0 / w["steer_rate"] ** 2
        q[lin.size] = 1.0 / w["heading_error"] ** 2
        q[lin.size + 1] = 1.0 / w["lateral_error"] ** 2
        q[lin.size + 2] = 1.0 / w["lateral_integral"] ** 2
        return np.diag(q), 1.0 / w["steer_torque"] ** 2

    def design(self, i: int, j: int) -> TurnDesign | None:
        """The design of node (speed i, lateral acceleration j), made on first use; None if
        the node has no steady turn or no stabilising design.

        K = R^-1 B'P from the Riccati equation of (A, B, Q, R); the preview gains from the
        optimal response to a known future curvature change w(t + s) (Tomizuka 1975, J. Dyn.
        Sys. Meas. Control 97, "Optimal continuous finite preview problem"; Sharp 2007,
        Vehicle System Dynamics 45, motorcycle steering by road preview): with
        x' = A x + B T + E w, T = -K x - R^-1 B' int_0^H exp(A_c' s) P E w(t + s) ds,
        A_c = A - B K, sampled every ``PREVIEW_STEP`` (trapezoid weights).
        """
        key = (i, j)
        if key not in self._designs:
            stored = self._store.load(i, j)
            if stored is MISSING:
                with one_blas_thread():  # 30 x 30: a second thread costs (core.blas)
                    design = self._design(i, j)
                self._store.save(i, j, design)
            else:
                design = None if stored is None else TurnDesign(**stored)
            self._designs[key] = design
        return self._designs[key]

    def _design(self, i: int, j: int) -> TurnDesign | None:
        """``design`` of node (i, j), made now."""
        speed = float(self.speeds[i])
        curvature = float(np.clip(self.accelerations[j] * self.gravity / speed**2,
                                  -MAX_DESIGN_CURVATURE, MAX_DESIGN_CURVATURE))
        try:
            turn = self.linearisation.trim(speed, curvature)
            a, b = self.linearisation.linearise(turn)
            e = self.linearisation.curvature_input(turn)
            q, r = self._q
            riccati = solve_continuous_are(a, b, q, np.array([[r]]))
        except (ModelError, np.linalg.LinAlgError, ValueError):
            return None
        gain = (b.T @ riccati)[0] / r
        closed = a - b @ gain[None, :]
        transition = expm(closed.T * PREVIEW_STEP)
        response = riccati @ e
        preview = np.empty(self.preview_times.size)
        for k in range(preview.size):
            preview[k] = float(b[:, 0] @ response) / r
            response = transition @ response
        preview *= PREVIEW_STEP
        preview[[0, -1]] *= 0.5
        trim = np.concatenate([turn.state, [turn.heading_error, 0.0, 0.0]])
        return TurnDesign(gain=gain, trim=trim, torque=turn.steer_torque, preview=preview,
                          turn=turn)

    @staticmethod
    def _bracket(nodes: tuple[float, ...], value: float) -> tuple[int, int, float]:
        """Indices of the nodes around ``value`` and the weight of the upper one."""
        value = min(max(value, nodes[0]), nodes[-1])
        upper = min(max(bisect.bisect_left(nodes, value), 1), len(nodes) - 1)
        lower = upper - 1
        return lower, upper, (value - nodes[lower]) / (nodes[upper] - nodes[lower])

    def scheduled(self, speed: float, curvature: float) -> list[tuple[float, TurnDesign]]:
        """The designs around ``speed`` and the lateral acceleration v^2 kappa / g of
        ``curvature``, with their bilinear interpolation weights."""
        i0, i1, wi = self._bracket(self._speed_nodes, speed)
        j0, j1, wj = self._bracket(self._acceleration_nodes,
                                   speed**2 * curvature / self.gravity)
        parts = []
        for i, weight_i in ((i0, 1.0 - wi), (i1, wi)):
            for j, weight_j in ((j0, 1.0 - wj), (j1, wj)):
                design = self.design(i, j) if weight_i * weight_j > 0.0 else None
                if design is not None:
                    parts.append((weight_i * weight_j, design))
        if not parts:
            # Beyond the designable turns: the nearest node of lower lateral acceleration.
            i = i0 if wi < 0.5 else i1
            centre = int(np.argmin(np.abs(self.accelerations)))
            j = j0 if abs(j0 - centre) < abs(j1 - centre) else j1
            for k in sorted(range(self.accelerations.size), key=lambda k: abs(k - j)):
                if abs(k - centre) <= abs(j - centre) and self.design(i, k) is not None:
                    return [(1.0, self.design(i, k))]
            raise ModelError("the path follower has no design for this bicycle at this "
                             "speed (no steady turn of the tyre plant found)",
                             field="speed", value=speed)
        total = sum(weight for weight, _ in parts)
        return [(weight / total, design) for weight, design in parts]

    def precompute(self, speed_range: tuple[float, float] | None = None,
                   max_lateral_acceleration: float | None = None) -> int:
        """Design every node up front (by default the whole grid; else the speed nodes that
        bracket ``speed_range`` (m/s) and the lateral-acceleration nodes that bracket
        +-``max_lateral_acceleration`` (g)), so that a live run never stops to design.
        Returns how many nodes have a design."""
        lo, hi = speed_range if speed_range is not None else (-math.inf, math.inf)
        limit = math.inf if max_lateral_acceleration is None else max_lateral_acceleration
        i_lo = self._bracket(self._speed_nodes, lo)[0]
        i_hi = self._bracket(self._speed_nodes, hi)[1]
        j_lo = self._bracket(self._acceleration_nodes, -limit)[0]
        j_hi = self._bracket(self._acceleration_nodes, limit)[1]
        return sum(self.design(i, j) is not None for i in range(i_lo, i_hi + 1)
                   for j in range(j_lo, j_hi + 1))

    def _blend(self, parts: list[tuple[float, TurnDesign]]
               ) -> tuple[NDArray[np.float64], list[float]]:
        """The designs of ``parts`` stacked for one product a step: row d is
        h_d = (K_d, P_d) over z = (x, w) (state and previewed curvature), with the constant
        c_d = T*_d + K_d x*_d + kappa_d sum(P_d), so that the node's torque
        T*_d - K_d (x - x*_d) - P_d (w - kappa_d) is c_d - h_d z. Kept per set of designs
        (the bracket changes only when the ride crosses a node)."""
        key = tuple(id(design) for _, design in parts)
        entry = self._blends.get(key)
        if entry is None:
            designs = [design for _, design in parts]
            stack = np.array([np.concatenate([d.gain, d.preview]) for d in designs])
            constants = [d.torque + float(d.gain @ d.trim)
                         + d.turn.curvature * float(np.sum(d.preview)) for d in designs]
            entry = self._blends[key] = (stack, constants, designs)
        return entry[0], entry[1]

    def blend_at(self, speed: float, curvature: float) -> tuple[
            list[float], NDArray[np.float64], list[float], list[float],
            tuple[tuple[Any, ...], list[tuple[int, int]]] | None]:
        """``scheduled`` and ``_blend`` of (``speed``, ``curvature``) as (weights, stack,
        constants, the designs' trim rolls, the bracket), with the designs of each bracket
        looked up once (kept per bracket and per which of its corners carry weight: only
        the weights change from step to step); the weights are ``scheduled``'s, operation
        for operation. The bracket is (its key: the node indices i0, i1, j0, j1 and whether
        each weight is 0 or 1; its weighted corners (a, b), the stack's rows), or None where
        the blend is not kept (beyond the designable turns, or a weight product that
        underflows: ``scheduled``'s own selection)."""
        i0, i1, wi = self._bracket(self._speed_nodes, speed)
        j0, j1, wj = self._bracket(self._acceleration_nodes,
                                   speed**2 * curvature / self.gravity)
        key = (i0, i1, j0, j1, wi == 0.0, wi == 1.0, wj == 0.0, wj == 1.0)
        entry = self._brackets.get(key)
        if entry is None:
            parts = self.scheduled(speed, curvature)
            designs = [design for _, design in parts]
            corners = [(a, b) for a in (0, 1) for b in (0, 1)
                       if self._corner_design(key, a, b) is not None]
            stack, constants = self._blend(parts)
            entry = (corners, stack, constants, [design.turn.roll for design in designs])
            if [id(self._corner_design(key, a, b)) for a, b in corners] != [
                    id(design) for design in designs]:
                # Beyond the designable turns (``scheduled``'s fallback): not kept.
                return [weight for weight, _ in parts], stack, constants, entry[3], None
            self._brackets[key] = entry
        corners, stack, constants, rolls = entry
        weights_i, weights_j = (1.0 - wi, wi), (1.0 - wj, wj)
        raw = [weights_i[a] * weights_j[b] for a, b in corners]
        if 0.0 in raw:
            # A product of two weights underflowed: ``scheduled`` leaves that design out.
            parts = self.scheduled(speed, curvature)
            stack, constants = self._blend(parts)
            return ([weight for weight, _ in parts], stack, constants,
                    [design.turn.roll for _, design in parts], None)
        total = sum(raw)
        return [weight / total for weight in raw], stack, constants, rolls, (key, corners)

    def _corner_design(self, key: tuple[Any, ...], a: int, b: int) -> TurnDesign | None:
        """The design at corner (a, b) of bracket ``key`` if it carries weight (the
        selection of ``scheduled``), else None."""
        i0, i1, j0, j1, wi_zero, wi_one, wj_zero, wj_one = key
        weight_i_zero = wi_one if a == 0 else wi_zero
        weight_j_zero = wj_one if b == 0 else wj_zero
        if weight_i_zero or weight_j_zero:
            return None
        return self.design((i0, i1)[a], (j0, j1)[b])

    def apply(self, plant: Any) -> None:
        """Apply the steer torque for the coming step from the plant's state and the path.

        T = sum_d w_d (T*_d - K_d (x - x*_d) - P_d (w - kappa_d)) over the scheduled designs d
        with their bilinear weights w_d (``scheduled``), evaluated as sum_d w_d (c_d - h_d z)
        with the designs stacked (``_blend``) and the reduced state, previewed curvature,
        products and sums in one compiled call (``turn_blend.follower_torque``): the same
        sum regrouped, so the torque moves by rounding only (about 1e-15 relative)."""
        x, y, _ = plant.ground_point()
        point = self.track.project(x, y)
        self.last = point
        self.integral = min(max(self.integral + point.lateral_offset * plant.dt,
                                -self.integral_limit), self.integral_limit)
        states = self.tyre_load.states
        lags = []
        for wheel in self.linearisation.lin.lagged:
            state = states[wheel]
            lags += [state.slip_force, state.slip_aligning_moment]
        road = plant.road
        slope_x, slope_y = road.slope(x, y)
        if slope_x == 0.0 and slope_y == 0.0:
            grade = 0.0  # level here: the heading does not matter (no DART read for it)
        else:
            yaw = plant.yaw
            grade = slope_x * math.cos(yaw) + slope_y * math.sin(yaw)
        indices = self._indices
        if indices is None or indices[0] is not plant.dof:
            lin = self.linearisation
            indices = self._indices = (plant.dof, index_array(plant.dof, lin.position_joints),
                                       index_array(plant.dof, lin.rate_joints),
                                       np.empty(lin.size))
        speed = plant.speed
        weights, stack, constants, rolls, _ = self.blend_at(speed, point.curvature)
        track = self.track
        torque, roll_reference = follower_torque(
            plant.positions(), plant.velocities(), indices[1], indices[2], np.array(lags),
            road.height(x, y), grade, point.heading, point.lateral_offset, self.integral,
            point.distance, speed, self.preview_times, track.distance, track.curvature,
            stack, np.array(constants), np.array(weights), np.array(rolls), indices[3])
        self.balance.roll_reference = roll_reference
        self.balance.last_torque = torque
        plant.apply_joint_torque("steer", torque)
