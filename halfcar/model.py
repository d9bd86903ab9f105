"""Equations of motion: parameters -> matrices and per-contact-mode linear systems.

Coordinates ``q = [x, phi, x1, x2]`` (body bounce [m], roll [rad], left and
right wheel hop [m]) are measured from static equilibrium.  With the
suspension deflections ``d = J q``, ``J = [[1, b1, -1, 0], [1, -b2, 0, -1]]``,
eqs. 1-4 read ``M q'' + C q' + K q = kt [0, 0, x_r1, x_r2]`` with

* ``M = diag(m, Ix, m1, m2)``,
* ``C = c J^T J``,
* ``K = k J^T J + kR e_phi e_phi^T + kt (e_x1 e_x1^T + e_x2 e_x2^T)``.

A tyre in the air (eqs. 5-6) loses its spring ``kt`` and its road input and
instead carries the constant ``-W_i``: the tyre force ``min(kt (x_i - x_ri), W_i)``
is continuous, only its slope jumps at lift-off.  With the harmonic road
written per wheel as ``x_ri = s_i sin(omega t) + c_i cos(omega t)``
(:func:`road_coefficients`), each of the four contact modes is a linear
time-invariant system in ``w = [q, q']``::

    w' = A w + b_sin sin(omega t) + b_cos cos(omega t) + b_const
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from .params import VehicleParams, check_vehicle

__all__ = [
    "COORDINATES",
    "MODES",
    "N_DOF",
    "Matrices",
    "ModeSystems",
    "fastest_rate",
    "matrices",
    "mode_index",
    "mode_systems",
    "natural_frequencies",
    "ramp_forcing",
    "road_coefficients",
    "static_state",
    "undamped_eigen",
    "wheel_airborne",
]

#: Generalised coordinates, in state order.
COORDINATES = ("x", "phi", "x1", "x2")
N_DOF = 4
#: Contact modes, indexed by ``left_airborne + 2 * right_airborne``.
MODES = ("both on road", "left airborne", "right airborne", "both airborne")


def mode_index(left_airborne: bool, right_airborne: bool) -> int:
    """Index into :data:`MODES` of a contact state."""
    return int(bool(left_airborne)) + 2 * int(bool(right_airborne))


def wheel_airborne(mode: int, wheel: int) -> bool:
    """Whether ``wheel`` (0 = left, 1 = right) is in the air in contact ``mode``."""
    return bool((mode >> wheel) & 1)


@dataclass(frozen=True)
class Matrices:
    """Second-order matrices of eqs. 1-4 (all tyres on the road).

    Attributes
    ----------
    M : ndarray, shape (4, 4)
        mass matrix [kg, kg m^2].
    C : ndarray, shape (4, 4)
        damping matrix [N s/m, N m s/rad].
    K_s : ndarray, shape (4, 4)
        suspension and anti-roll stiffness, tyres excluded [N/m, N m/rad].
    K : ndarray, shape (4, 4)
        ``K_s`` plus both tyre springs [N/m, N m/rad].
    F : ndarray, shape (4, 2)
        road-input matrix: the generalised force per metre of road under the
        left (column 0) and right (column 1) wheel [N/m].
    """

    M: NDArray[np.float64]
    C: NDArray[np.float64]
    K_s: NDArray[np.float64]
    K: NDArray[np.float64]
    F: NDArray[np.float64]


def matrices(vehicle: VehicleParams) -> Matrices:
    """Mass, damping and stiffness matrices of ``vehicle`` (eqs. 1-4)."""
    v = check_vehicle(vehicle)  # every computation starts here: one clear message for all
    J = np.array([[1.0, v.b1, -1.0, 0.0], [1.0, -v.b2, 0.0, -1.0]])
    JtJ = J.T @ J
    K_s = v.k * JtJ
    K_s[1, 1] += v.kR
    K = K_s.copy()
    K[2, 2] += v.kt
    K[3, 3] += v.kt
    F = np.zeros((N_DOF, 2))
    F[2, 0] = v.kt
    F[3, 1] = v.kt
    M = np.diag([v.m, v.Ix, v.m1, v.m2])
    return Matrices(M=M, C=v.c * JtJ, K_s=K_s, K=K, F=F)


def road_coefficients(
    y01: float, y02: float, phase_left: float = 0.0, phase_right: float = 0.0
) -> NDArray[np.float64]:
    """The harmonic road per wheel as ``x_ri = s_i sin(omega t) + c_i cos(omega t)``.

    Parameters
    ----------
    y01, y02 : float
        road amplitudes under the left and right wheel [m].
    phase_left, phase_right : float
        phases at t = 0 [rad]: ``x_ri = y0i sin(omega t + phase_i)``.

    Returns
    -------
    ndarray, shape (2, 2)
        row ``i`` is ``(s_i, c_i)`` [m].
    """
    return np.array([
        [y01 * np.cos(phase_left), y01 * np.sin(phase_left)],
        [y02 * np.cos(phase_right), y02 * np.sin(phase_right)],
    ])


@dataclass(frozen=True)
class ModeSystems:
    """First-order systems ``w' = A w + b_sin sin(wt) + b_cos cos(wt) + b_const`` per contact mode.

    Attributes
    ----------
    A : ndarray, shape (4, 8, 8)
        state matrix of each mode [1/s, 1/s^2].
    b_sin, b_cos : ndarray, shape (4, 8)
        the harmonic road forcing [m/s^2, rad/s^2]; zero for a wheel in the air.
    b_const : ndarray, shape (4, 8)
        constant forcing: ``-W_i / m_i`` on the acceleration of an airborne
        wheel, else zero [m/s^2].
    road : ndarray, shape (2, 2)
        the road the forcing is for, as :func:`road_coefficients` [m].
    """

    A: NDArray[np.float64]
    b_sin: NDArray[np.float64]
    b_cos: NDArray[np.float64]
    b_const: NDArray[np.float64]
    road: NDArray[np.float64]

    @property
    def forcing(self) -> NDArray[np.float64]:
        """``[b_sin, b_cos]`` stacked as the columns of ``B``, shape (4, 8, 2)."""
        return np.ascontiguousarray(np.stack((self.b_sin, self.b_cos), axis=-1))


def _mode_stiffness(vehicle: VehicleParams, mats: Matrices, mode: int) -> tuple[NDArray, NDArray]:
    """Stiffness ``K`` (4, 4) and constant force (4,) of contact ``mode``: a tyre on the road adds
    ``kt`` to its wheel; a wheel in the air loses its static tyre load ``W_i``."""
    K = mats.K_s.copy()
    f_const = np.zeros(N_DOF)
    for wheel in range(2):
        dof = 2 + wheel
        if wheel_airborne(mode, wheel):
            f_const[dof] = -vehicle.static_loads[wheel]
        else:
            K[dof, dof] += vehicle.kt
    return K, f_const


def mode_systems(
    vehicle: VehicleParams, y01: float, y02: float, phase_left: float = 0.0, phase_right: float = 0.0
) -> ModeSystems:
    """The four contact modes' linear systems for the road ``x_ri = y0i sin(omega t + phase_i)``.

    Parameters
    ----------
    vehicle : VehicleParams
    y01, y02 : float
        road amplitudes [m].
    phase_left, phase_right : float
        road phases at t = 0 [rad].
    """
    mats = matrices(vehicle)
    Minv = np.diag(1.0 / np.diag(mats.M))
    road = road_coefficients(y01, y02, phase_left, phase_right)
    A = np.zeros((4, 8, 8))
    b_sin = np.zeros((4, 8))
    b_cos = np.zeros((4, 8))
    b_const = np.zeros((4, 8))
    for mode in range(4):
        K, f_const = _mode_stiffness(vehicle, mats, mode)
        f_sin = np.zeros(N_DOF)
        f_cos = np.zeros(N_DOF)
        for wheel in range(2):
            if not wheel_airborne(mode, wheel):
                f_sin[2 + wheel] = vehicle.kt * road[wheel, 0]
                f_cos[2 + wheel] = vehicle.kt * road[wheel, 1]
        A[mode, :4, 4:] = np.eye(4)
        A[mode, 4:, :4] = -Minv @ K
        A[mode, 4:, 4:] = -Minv @ mats.C
        b_sin[mode, 4:] = Minv @ f_sin
        b_cos[mode, 4:] = Minv @ f_cos
        b_const[mode, 4:] = Minv @ f_const
    return ModeSystems(A=A, b_sin=b_sin, b_cos=b_cos, b_const=b_const, road=road)


def ramp_forcing(vehicle: VehicleParams) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """How a piecewise-linear road drives each mode: ``B`` (4, 8, 4) and ``C`` (2, 4).

    The input state is ``u = [r1, r2, r1', r2']``; a wheel on the road feels
    ``kt r_i / m_i`` on its acceleration, a wheel in the air nothing.  The
    road under wheel i is ``C[i] . u = r_i``.
    """
    B = np.zeros((4, 8, 4))
    masses = (vehicle.m1, vehicle.m2)
    for mode in range(4):
        for wheel in range(2):
            if not wheel_airborne(mode, wheel):
                B[mode, 6 + wheel, wheel] = vehicle.kt / masses[wheel]
    C = np.zeros((2, 4))
    C[0, 0] = C[1, 1] = 1.0
    return B, C


def undamped_eigen(mats: Matrices) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(omega^2, V)`` of ``K v = omega^2 M v`` (tyres on the road): ascending, ``V^T M V = I``.

    The generalised symmetric eigenproblem (scipy ``eigh``); ``omega^2`` [rad^2/s^2]
    clipped at 0, column ``j`` of ``V`` mode ``j`` in ``x, phi, x1, x2``.
    """
    omega2, shapes = scipy.linalg.eigh(mats.K, mats.M)
    return np.clip(omega2, 0.0, None), shapes


def natural_frequencies(vehicle: VehicleParams) -> NDArray[np.float64]:
    """Undamped natural frequencies with both tyres on the road [rad/s], ascending."""
    return np.sqrt(undamped_eigen(matrices(vehicle))[0])


def static_state(vehicle: VehicleParams, road_left: float, road_right: float) -> NDArray[np.float64]:
    """Static equilibrium at rest on a road standing at ``(road_left, road_right)`` [m].

    ``[q, 0]``: both tyres down (``K q = F r``; exactly zero on a level road)
    where that leaves both compressed.  On a road so uneven that a tyre would
    have to pull on it, that wheel hangs in its suspension instead (its tyre
    force zero, the other tyre carrying the car): the equilibrium of that
    contact mode, in which the hanging wheel is clear of its road.

    Raises
    ------
    ValueError
        when no contact mode has an equilibrium (not seen: a car with both
        wheels hanging has none, and one wheel always reaches the road).
    """
    mats = matrices(vehicle)
    road = np.array([road_left, road_right], dtype=float)
    x_T = np.array(vehicle.static_compressions)
    tol = 1e-12 * max(float(np.abs(road).max()), float(x_T.max()))

    def at_rest(mode: int) -> tuple[NDArray, NDArray]:
        """The equilibrium of ``mode`` and its tyre gaps."""
        K, force = _mode_stiffness(vehicle, mats, mode)
        for wheel in range(2):
            if not wheel_airborne(mode, wheel):
                force[2 + wheel] += vehicle.kt * road[wheel]
        q = np.linalg.solve(K, force)
        return q, q[2:] - road - x_T

    q, gap = at_rest(0)
    if np.all(gap <= tol):
        return np.concatenate([q, np.zeros(4)])
    for wheel in np.argsort(-gap):  # the tyre that would pull hardest hangs first
        if gap[wheel] <= tol:
            break
        q, gap_m = at_rest(1 << int(wheel))
        if gap_m[wheel] >= -tol and gap_m[1 - wheel] <= tol:
            return np.concatenate([q, np.zeros(4)])
    raise ValueError(f"no static equilibrium on a road standing at {road_left:g} m (left) and "
                     f"{road_right:g} m (right)")


def fastest_rate(systems: ModeSystems) -> float:
    """Largest eigenvalue modulus of any mode's ``A`` [rad/s].

    It sets the event-detection step: no mode oscillates faster than this.
    """
    return float(max(np.abs(np.linalg.eigvals(a)).max() for a in systems.A))
