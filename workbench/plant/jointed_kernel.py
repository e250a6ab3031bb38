"""The jointed rider's fast step in one compiled call (numba): every constraint row, the mass
matrix and the constrained solve from one read of the state.

The fast stepper (``steppers.FastStepper``) solves, once a step,

    [ M  -A^T ] [ q'+ ]   [ M q' + dt (tau - h) ]
    [ A   0   ] [ L   ] = [ v_target            ]

with A the rows of its constraints in their order. For the jointed rider rolling on a flat
road those are the two wheels' rolling rows (``rolling_kernel.flat_rolling_rows``: the
knife-edge contact, Meijaard 2007 §3), the rider's loop closures
(``rider_kernel.rider_velocity_rows``: feet on the pedals, knees and elbows in their planes,
the ankle profile, hands on the bar; paper §4.1-4.3) and the crank's transmission
q'_hub - G q'_crank = 0 (``constraints.Transmission``), and M is assembled from the body
reads, M = sum m J_c^T J_c + J_w^T I J_w (``body_reads.assemble_mass_matrix``, Featherstone
§6.2). ``jointed_velocity_step`` calls those same compiled functions on the same arrays in
the same order and then ``kkt.solve_tree_velocity_step`` (M = L^T L along the kinematic
tree, Featherstone §6.5, as the block-by-block stepper does with the reads' M): the state
of every step is the block-by-block stepper's to the bit
(``tests/loads/test_jointed_step.py``), in one dispatch instead of five and without the
Python between them.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..core.kernel_cache import njit
from .body_reads import assemble_mass_matrix
from .kkt import solve_tree_velocity_step
from .rider_kernel import rider_velocity_rows
from .rolling_kernel import flat_rolling_rows


@njit(cache=True)
def jointed_velocity_step(poses: NDArray[np.float64], jacobians: NDArray[np.float64],
                          dofs: NDArray[np.int64], counts: NDArray[np.int64],
                          masses: NDArray[np.float64], centres: NDArray[np.float64],
                          inertias: NDArray[np.float64], work: NDArray[np.float64],
                          mass: NDArray[np.float64], parents: NDArray[np.int64],
                          wheels: NDArray[np.int64],
                          radii: NDArray[np.float64], elevation: float, rate: float,
                          rider: tuple, rider_rows: int, drive: NDArray[np.int64],
                          gear_ratio: float, q: NDArray[np.float64],
                          breaks: NDArray[np.float64], coefficients: NDArray[np.float64],
                          points: NDArray[np.float64], point_jacobians: NDArray[np.float64],
                          force: NDArray[np.float64], bias: NDArray[np.float64],
                          qd: NDArray[np.float64], dt: float, rows: NDArray[np.float64],
                          target: NDArray[np.float64], factor: NDArray[np.float64],
                          reduced: NDArray[np.float64], schur: NDArray[np.float64],
                          solution: NDArray[np.float64], out: NDArray[np.float64]) -> int:
    """Fill ``rows`` and ``target`` (the rolling rows 0-5, the rider's next ``rider_rows``,
    the transmission's last), ``mass`` (M from the reads) and ``solution`` (q'+, L) of the
    module docstring's system; ``out[0]`` the largest position error of the rows (m or rad,
    ``FastStepper.drift``). Returns ``solve_velocity_step``'s pivot code (0: solved).

    ``poses``/``jacobians``/``dofs``/``counts`` the body reads, ``masses``/``centres``/
    ``inertias``/``work`` the mass matrix's data and ``parents`` the dofs' tree
    (``BodyReads``); ``wheels`` the two wheel
    nodes (rear, front), ``radii`` theirs; ``rider`` the nine index tables of
    ``RiderConstraints`` (``rider_velocity_rows``' arguments from ``point_node`` to
    ``lean``); ``drive`` (hub dof, crank dof); ``breaks``/``coefficients`` the ankle
    profile's spline; ``force`` tau, ``bias`` h (DART's Coriolis and gravity forces)."""
    drift = 0.0
    for k in range(wheels.shape[0]):
        node = wheels[k]
        height = flat_rolling_rows(jacobians[node], dofs[node, :counts[node]],
                                   poses[node, 2, 3], radii[k], elevation, rate, 3 * k,
                                   rows, target)
        if height > drift:
            drift = height
        elif -height > drift:
            drift = -height
    first = 3 * wheels.shape[0]
    error = rider_velocity_rows(poses, jacobians, dofs, counts, rider[0], rider[1], rider[2],
                                rider[3], rider[4], rider[5], rider[6], rider[7], rider[8],
                                q, breaks, coefficients, rate, points, point_jacobians,
                                rows[first:first + rider_rows],
                                target[first:first + rider_rows])
    if error > drift:
        drift = error
    last = first + rider_rows
    rows[last, drive[0]] = 1.0
    rows[last, drive[1]] = -gear_ratio
    target[last] = 0.0
    out[0] = drift
    assemble_mass_matrix(poses, jacobians, dofs, counts, masses, centres, inertias, work, mass)
    return solve_tree_velocity_step(mass, parents, rows, target, force, bias, qd, dt,
                                    factor, reduced, schur, solution)
