"""Weave and capsize on tyres: the tyre-mode plant linearised numerically.

The plant in ``contact="tyre"`` mode has no rolling constraints: the ground forces come from
the tyre load (``workbench.loads.tyres``). About steady, upright, straight running at speed v
(vertical equilibrium on the tyres' static deflection), its full first-order state

    x = (q, q', F_slip, M_slip)       q: the skeleton's positions (free joint, steer, hubs)

with the relaxation lags F' = (F_ss - F) |V_x| / sigma of each tyre, is differentiated by
central differences: A = df/dx. Its eigenvalues hold the rolling bicycle's weave, capsize and
castering modes (Meijaard 2007) next to the tyre and suspension modes; weave and capsize are
picked as the eigenvalues nearest the rigid-contact model's (``workbench.reduced.whipple``), and
their critical speeds found where the real parts cross zero.

With very stiff tyres and no relaxation (``stiff_tyres``) the slip velocities vanish and the
plant becomes the rolling Whipple bicycle: its weave speed must equal the benchmark's
(Meijaard 2007: 4.2924 m/s). With realistic tyres the weave and capsize speeds move; the
direction is what Adv. Mech. Eng. 2015 (doi 10.1177/1687814015622596) reports: weave less
stable, capsize stabilised, mainly through the camber (twisting) torque.

Uses the plant's public state and acceleration calls: ``set_configuration`` (a raw state, no
constraint enforced), ``generalized_accelerations`` and ``clear_forces``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq
from tqdm import tqdm

from ..components.tyre import TyreParameters, tyres_from_model_sections
from ..core.errors import ModelError
from ..core.process_pool import checked_jobs, run_all
from ..loads.tyres import TyreContactLoad
from ..model.files import Model, load_model
from ..plant import build_plant
from ..plant.rotations import rotation_vector_rate
from ..reduced.whipple import eigen, eigenvalues_at, label_modes, linear_matrices

WHEELS = ("rear", "front")


def stiff_tyres() -> TyreParameters:
    """A tyre that approaches rolling without slip: cornering and longitudinal stiffness 1e4
    per rad (1000 x the paper's), no relaxation, vertical stiffness 1e8 N/m, and none of the
    effects a knife-edge wheel lacks (camber force, aligning and twisting moments, crown
    width, rolling resistance)."""
    return TyreParameters(cornering_stiffness_per_load=1.0e4, camber_stiffness_per_load=0.0,
                          aligning_stiffness_per_load=0.0, twisting_stiffness_per_load=0.0,
                          relaxation_length=0.0, vertical_stiffness=1.0e8,
                          vertical_damping=2.0e4, rolling_resistance=0.0,
                          longitudinal_stiffness_per_load=1.0e4, crown_radius=0.0)


class TyrePlantLinearisation:
    """The tyre plant of ``model`` with (rear, front) ``tyres``, ready to linearise.

    ``controller``: a load whose torques depend only on the state (``BalanceController``),
    to linearise the closed loop.
    """

    def __init__(self, model: Model | str, tyres: tuple[TyreParameters, TyreParameters],
                 *, controller: object | None = None) -> None:
        self.model = load_model(model) if isinstance(model, str) else model
        self.plant = build_plant(self.model, contact="tyre", stepper="fast", dt=0.001,
                                 crank_joint=False)
        self.load = TyreContactLoad(self.model, rear=tyres[0], front=tyres[1])
        self.n = self.plant.n
        self.lagged = [w for w in WHEELS if self.load.parameters[w].relaxation_length > 0]
        self.controller = controller
        self._rotation_vector_rate = rotation_vector_rate

    def _set(self, x: NDArray[np.float64]) -> None:
        n = self.n
        self.plant.set_configuration(x[:n], x[n:2 * n])
        for k, wheel in enumerate(self.lagged):
            self.load.states[wheel].slip_force = float(x[2 * n + 2 * k])
            self.load.states[wheel].slip_aligning_moment = float(x[2 * n + 2 * k + 1])

    def derivative(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """x' at state x (see the module docstring)."""
        n = self.n
        self._set(x)
        plant = self.plant
        plant.clear_forces()
        self.load.apply_for(plant, 0.0)
        lag_rates = []
        if self.lagged:
            targets = self.load.steady_lag_targets(plant)
            for wheel in self.lagged:
                force_ss, moment_ss, rate = targets[wheel]
                state = self.load.states[wheel]
                lag_rates += [(force_ss - state.slip_force) * rate,
                              (moment_ss - state.slip_aligning_moment) * rate]
        self._set(x)  # the lag states must not move inside the acceleration solve
        if self.controller is not None:
            self.controller.apply(plant)
        qdd = plant.generalized_accelerations()
        plant.clear_forces()
        q, qd = x[:n], x[n:2 * n]
        q_rate = qd.copy()
        q_rate[0:3] = self._rotation_vector_rate(q[0:3], qd[0:3])
        return np.concatenate([q_rate, qdd, lag_rates])

    def equilibrium(self, speed: float) -> NDArray[np.float64]:
        """Upright straight running at ``speed`` on the tyres' static deflection: the rolling
        reset, then Newton's method on the hub height and pitch so that the heave and pitch
        accelerations vanish."""
        plant = self.plant
        plant.reset(speed=speed)
        x = np.concatenate([plant.skeleton.getPositions(), plant.skeleton.getVelocities(),
                            np.zeros(2 * len(self.lagged))])
        n = self.n
        # Start from the static deflections F / k (pen > 0, so the tyre forces have slopes),
        # lowering the rear hub and pitching nose down about it.
        static = self.load.static_loads(plant)
        loads = {w: static[w] if static[w] is not None else 0.5 * plant.total_mass * 9.81
                 for w in WHEELS}
        deflection = {w: loads[w] / self.load.parameters[w].vertical_stiffness for w in WHEELS}
        x[5] -= deflection["rear"]
        x[1] += (deflection["front"] - deflection["rear"]) / self.model.benchmark.w
        # unknowns: rotation-vector y component (pitch) and z of the rear hub
        unknowns = (1, 5)
        residual_rows = (n + 1, n + 5)   # angular acceleration about y, vertical acceleration
        for _ in range(12):
            f0 = self.derivative(x)[list(residual_rows)]
            if np.max(np.abs(f0)) < 1e-8:
                break
            jac = np.zeros((2, 2))
            for j, index in enumerate(unknowns):
                dx = np.zeros_like(x)
                dx[index] = 1e-7
                jac[:, j] = (self.derivative(x + dx)[list(residual_rows)] - f0) / 1e-7
            x[list(unknowns)] -= np.linalg.solve(jac, f0)
        return x

    def eigenvalues(self, speed: float) -> NDArray[np.complex128]:
        """Eigenvalues of A = df/dx about the equilibrium at ``speed``."""
        x0 = self.equilibrium(speed)
        m = x0.size
        a = np.zeros((m, m))
        for j in range(m):
            h = 1e-6 * max(1.0, abs(x0[j]))
            dx = np.zeros(m)
            dx[j] = h
            a[:, j] = (self.derivative(x0 + dx) - self.derivative(x0 - dx)) / (2 * h)
        return np.linalg.eigvals(a)


@dataclass(frozen=True)
class TyreModes:
    """Weave (upper of the pair) and capsize eigenvalues of the tyre plant at one speed."""

    speed: float
    weave: complex
    capsize: float


def tyre_modes(lin: TyrePlantLinearisation, speed: float) -> TyreModes:
    """Pick weave and capsize from the tyre plant's eigenvalues at ``speed``: the ones nearest
    the rolling (benchmark-form) model's weave and capsize eigenvalues."""
    eig = lin.eigenvalues(speed)
    rolling, modes = label_modes(eigenvalues_at(linear_matrices(lin.model.benchmark), [speed]))
    rolling, modes = rolling[0], modes[0]
    weave_ref = rolling[0] if rolling[0].imag >= 0 else rolling[1]
    capsize_ref = rolling[2].real
    candidates = eig[eig.imag >= 0]
    weave = candidates[np.argmin(np.abs(candidates - weave_ref))]
    real = eig[np.abs(eig.imag) < 1e-6].real
    real = real[np.abs(real) > 1e-4] if np.any(np.abs(real) > 1e-4) else real
    capsize = float(real[np.argmin(np.abs(real - capsize_ref))])
    return TyreModes(speed=speed, weave=complex(weave), capsize=capsize)


def critical_speed(lin: TyrePlantLinearisation, mode: str, low: float, high: float,
                   tolerance: float = 1e-4) -> float:
    """Speed in [low, high] where the ``mode`` ("weave" or "capsize") eigenvalue's real part
    crosses zero (Brent's method). ModelError if it does not change sign there."""
    def real_part(v: float) -> float:
        modes = tyre_modes(lin, v)
        return modes.weave.real if mode == "weave" else modes.capsize

    a, b = real_part(low), real_part(high)
    if a * b > 0:
        raise ModelError(f"the {mode} eigenvalue does not cross zero between {low} and "
                         f"{high} m/s ({a:.3g}, {b:.3g})", field="speeds", value=(low, high))
    return float(brentq(real_part, low, high, xtol=tolerance))


TYRE_SETS = ("model", "stiff")
"""The tyres ``tyre_stability`` can put on a model: its own ``[tyres]`` table (the paper's
values where absent) or ``stiff_tyres``."""


@dataclass(frozen=True)
class TyreStability:
    """Weave and capsize of the tyre plant beside the rolling (knife-edge) model's.

    Per speed (m/s): the tyre plant's weave eigenvalue (upper of the pair) and capsize
    eigenvalue (``tyre_modes``) and the rolling model's (Meijaard 2007; NaN where that mode
    does not exist at that speed). Critical speeds in m/s, None where the mode does not cross
    zero in the range: the weave speed where the weave's real part turns negative, the
    capsize speed where the capsize eigenvalue turns positive. ``tyres``: the tyre set's
    name (``TYRE_SETS``), or "given" for tyres passed as parameters.
    """

    model_name: str
    tyres: str
    speeds: NDArray[np.float64]
    tyre_weave: NDArray[np.complex128]
    tyre_capsize: NDArray[np.float64]
    rolling_weave: NDArray[np.complex128]
    rolling_capsize: NDArray[np.float64]
    tyre_weave_speed: float | None
    tyre_capsize_speed: float | None
    rolling_weave_speed: float | None
    rolling_capsize_speed: float | None

    def to_json_dict(self) -> dict[str, object]:
        """The JSON object of ``workbench tyre-stability --json`` (NaN and None as null)."""
        def number(x: float) -> float | None:
            return float(x) if x is not None and np.isfinite(x) else None

        def series(values: NDArray) -> list[float | None]:
            return [number(x) for x in values]

        return {
            "model": self.model_name, "tyres": self.tyres,
            "rolling": {"weave_speed": number(self.rolling_weave_speed),
                        "capsize_speed": number(self.rolling_capsize_speed)},
            "tyre": {"weave_speed": number(self.tyre_weave_speed),
                     "capsize_speed": number(self.tyre_capsize_speed)},
            "speeds": series(self.speeds),
            "tyre_weave_real": series(self.tyre_weave.real),
            "tyre_weave_frequency_hz": series(np.abs(self.tyre_weave.imag) / (2 * np.pi)),
            "tyre_capsize": series(self.tyre_capsize),
            "rolling_weave_real": series(self.rolling_weave.real),
            "rolling_weave_frequency_hz": series(np.abs(self.rolling_weave.imag)
                                                 / (2 * np.pi)),
            "rolling_capsize": series(self.rolling_capsize),
        }


def _first_crossing(lin: TyrePlantLinearisation, mode: str, speeds: NDArray[np.float64],
                    values: NDArray[np.float64], falling: bool) -> float | None:
    """The lowest speed where ``values`` (real parts at ``speeds``) change sign, downwards
    if ``falling``, refined by ``critical_speed``; None if they do not."""
    for k in range(len(speeds) - 1):
        a, b = values[k], values[k + 1]
        if (a > 0 >= b) if falling else (a < 0 <= b):
            return critical_speed(lin, mode, float(speeds[k]), float(speeds[k + 1]))
    return None


def modes_at(model: Model, tyres: tuple[TyreParameters, TyreParameters],
             speeds: list[float]) -> list[TyreModes]:
    """``tyre_modes`` at each of ``speeds`` on a plant of its own (one process's share of a
    sweep: the modes at a speed do not depend on the speeds linearised before it)."""
    lin = TyrePlantLinearisation(model, tyres)
    return [tyre_modes(lin, speed) for speed in speeds]


def tyre_stability(model: Model | str, speeds: NDArray[np.float64], *,
                   tyres: str | tuple[TyreParameters, TyreParameters] = "model",
                   progress: bool = False, jobs: int = 1) -> TyreStability:
    """Weave and capsize against speed on tyres and on knife-edge wheels (``TyreStability``).

    ``tyres``: "model" (the model's ``[tyres]``, the paper's values by default), "stiff"
    (``stiff_tyres``, which must reproduce the rolling model) or a (rear, front) pair of
    ``TyreParameters`` (a scenario's tyres: ``workbench.scenario.build.tyres_of``; the
    result's ``tyres`` then reads "given"). The tyre plant is linearised
    numerically at every speed (``TyrePlantLinearisation``); the rolling model's eigenvalues
    are the benchmark form's (Meijaard 2007, eq. A 1), its critical speeds found as roots.
    ``jobs`` > 1 shares the sweep among that many processes (``workbench.core.process_pool``,
    ``modes_at``), with the same numbers; the critical speeds are refined here.
    """
    given = not isinstance(tyres, str)
    if given and not (len(tyres) == 2
                      and all(isinstance(t, TyreParameters) for t in tyres)):
        raise ModelError("tyres must be a tyre set's name or a (rear, front) pair of "
                         "TyreParameters", field="tyres", value=repr(tyres))
    if not given and tyres not in TYRE_SETS:
        raise ModelError(f"unknown tyre set (expected one of {', '.join(TYRE_SETS)})",
                         field="tyres", value=tyres)
    model = load_model(model) if isinstance(model, str) else model
    v = np.asarray(speeds, dtype=float)
    if v.ndim != 1 or v.size < 2 or not np.all(np.isfinite(v)) or v.min() <= 0.0 \
            or np.any(np.diff(v) <= 0.0):
        raise ModelError("speeds must be at least two increasing positive numbers of m/s",
                         field="speeds", value=np.asarray(speeds).tolist())
    if given:
        tyre_pair = (tyres[0], tyres[1])
    elif tyres == "stiff":
        tyre_pair = (stiff_tyres(), stiff_tyres())
    else:
        tyre_pair = tyres_from_model_sections(model.sections, source=model.source)
    lin = TyrePlantLinearisation(model, tyre_pair)
    if checked_jobs(jobs, field="jobs") == 1:
        modes = [tyre_modes(lin, float(speed)) for speed in
                 tqdm(v, desc="tyre plant eigenvalues", unit="speed", disable=not progress)]
    else:
        calls = [(modes_at, (model, tyre_pair, chunk.tolist()))
                 for chunk in np.array_split(v, min(v.size, 4 * jobs))]
        modes = [m for part in run_all(calls, jobs=jobs, progress=progress,
                                       desc="tyre plant eigenvalues", unit="part")
                 for m in part]
    weave = np.array([m.weave for m in modes])
    capsize = np.array([m.capsize for m in modes])
    rolling = eigen(model.benchmark, v)
    rolling_weave = np.where(rolling.modes[:, 0] == "weave", rolling.eigenvalues[:, 0], np.nan)
    rolling_capsize = np.where(rolling.modes[:, 2] == "capsize",
                               rolling.eigenvalues[:, 2].real, np.nan)
    return TyreStability(
        model_name=model.name, tyres="given" if given else tyres, speeds=v, tyre_weave=weave, tyre_capsize=capsize,
        rolling_weave=rolling_weave, rolling_capsize=rolling_capsize,
        tyre_weave_speed=_first_crossing(lin, "weave", v, weave.real, falling=True),
        tyre_capsize_speed=_first_crossing(lin, "capsize", v, capsize, falling=False),
        rolling_weave_speed=rolling.weave_speed, rolling_capsize_speed=rolling.capsize_speed)
