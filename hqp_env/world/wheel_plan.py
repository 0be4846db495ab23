r"""One control period of the wheel model in one compiled call (:mod:`hqp_env.world.wheels`).

For n robots, with W the wheel matrix ((v, ω) ↦ (ω_l, ω_r) = W (v, ω),
:func:`~hqp_env.common.unicycle.wheel_matrix`) and clip(·) each wheel speed clipped to
[ω_min, ω_max]:

1. commanded ω_c = (v, ω) Wᵀ per robot, saturated ω_s = clip(ω_c);
2. limiter (when a_max or α_max is finite): target q_cmd = ω_s W⁻ᵀ if some wheel was clipped
   by more than the clip tolerance, else the command; the setpoint q moves to q_cmd where
   |q_cmd - q| <= (a_max T, α_max T) elementwise, else by that step towards it; if any
   setpoint fell short, ω_s = clip(q Wᵀ);
3. lag (τ > 0 for some robot): with d = exp(-h / τ) per robot and g = τ / h (1 - d), the
   wheel speeds ω_0 at the period's start and D_j = d^j, the mean over substep j is
   ω̄_j = ω_s + (ω_0 - ω_s) D_j g and the speed at the period's end ω_s + (ω_0 - ω_s) D_k
   (k substeps); without lag the speeds are ω_s throughout;
4. rim speeds ρ r ω̄ [m/s] with ρ r the actual radius.

The products with W and W⁻¹ are BLAS products (``np.dot``), as numpy's ``@`` computes them,
and the powers D_j are the caller's: the same bits as the numpy code this replaces.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["plan_wheels"]

_MATRIX = numba.float64[:, ::1]
# Inputs only: writable arrays pass too, and the readout's read-only ones (the speeds).
_INPUT = numba.types.Array(numba.float64, 2, "C", readonly=True)
_VECTOR = numba.types.Array(numba.float64, 1, "C", readonly=True)
_SIGNATURE = numba.types.UniTuple(_MATRIX, 2)(
    _INPUT,
    _MATRIX,
    _INPUT,
    _INPUT,
    _INPUT,
    _VECTOR,
    _VECTOR,
    _INPUT,
    _VECTOR,
    numba.float64[:, :, ::1],
    _MATRIX,
)


@numba.njit(_MATRIX(_INPUT, _INPUT), cache=True)
def _wheel_speeds(twists, wheels):
    """(ω_l, ω_r) = (v, ω) Wᵀ per row, (n, 2): numpy's ``twists @ wheels.T``."""
    return np.dot(twists, wheels.T)


@numba.njit(_MATRIX(_INPUT, _INPUT), cache=True)
def _twists(speeds, inverse):
    """(v, ω) = (ω_l, ω_r) W⁻ᵀ per row, (n, 2): numpy's ``speeds @ inverse``."""
    return np.dot(speeds, inverse)


@numba.njit(_MATRIX(_INPUT, numba.float64, numba.float64), cache=True)
def _clip(wheels, low, high):
    """Every wheel speed clipped to [low, high], as np.minimum(np.maximum(·, low), high)."""
    out = np.empty_like(wheels)
    for i in range(wheels.shape[0]):
        for j in range(2):
            value = wheels[i, j]
            value = value if value >= low else low
            out[i, j] = value if value <= high else high
    return out


@numba.njit(numba.boolean(_INPUT, _INPUT, numba.float64), cache=True)
def _clipped(saturated, wheels, tolerance):
    """Whether some wheel speed was clipped by more than ``tolerance``."""
    for i in range(wheels.shape[0]):
        for j in range(2):
            if abs(saturated[i, j] - wheels[i, j]) > tolerance:
                return True
    return False


@numba.njit(numba.boolean(_MATRIX, _INPUT, _VECTOR), cache=True)
def _limit(setpoints, target, reach):
    """Move the setpoints (n, 2) towards the target by at most ``reach`` (2,), in place.

    Returns whether a setpoint fell short (else they are the target, bit for bit).
    """
    short = False
    for i in range(target.shape[0]):
        for j in range(2):
            short |= not abs(target[i, j] - setpoints[i, j]) <= reach[j]
    for i in range(target.shape[0]):
        for j in range(2):
            change = target[i, j] - setpoints[i, j]
            if not short or abs(change) <= reach[j]:
                setpoints[i, j] = target[i, j]
            else:
                setpoints[i, j] = setpoints[i, j] + math.copysign(reach[j], change)
    return short


@numba.njit(_SIGNATURE, cache=True)
def plan_wheels(
    commands, setpoints, speeds, wheels, twists, radius, mean_gain, powers, limits, rims, final_rims
):
    """The period's commanded wheel speeds and speeds at its end; its rim speeds in place.

    Args:
        commands: (v [m/s], ω [rad/s]) per robot, (n, 2), finite.
        setpoints: the limiter's (v, ω) per robot, (n, 2), moved in place.
        speeds: the wheel speeds (ω_l, ω_r) [rad/s] at the period's start, (n, 2).
        wheels: W, (2, 2) (multiplied by its transposed view, as numpy's ``@`` did).
        twists: W⁻ᵀ, (2, 2): (ω_l, ω_r) W⁻ᵀ = (v, ω).
        radius: ρ r [m] per robot, (n,).
        mean_gain: g per robot, (n,), 0 without lag.
        powers: D_j for j = 0..k, (k + 1, n); no rows without lag.
        limits: (ω_min, ω_max [rad/s], clip tolerance [rad/s], a_max T [m/s],
            α_max T [rad/s]), infinite steps for no limiter.
        rims: filled with the rim speeds ρ r ω̄ [m/s] per substep, (k, n, 2), or (1, n, 2)
            without lag.
        final_rims: filled with the rim speeds [m/s] at the period's end, (n, 2); without
            lag it may be ``rims[0]``.

    Returns:
        The commanded wheel speeds and the wheel speeds at the period's end [rad/s], (n, 2)
        each, new arrays.
    """
    low, high, tolerance = limits[0], limits[1], limits[2]
    reach = limits[3:5]
    commanded = _wheel_speeds(commands, wheels)
    saturated = _clip(commanded, low, high)
    if math.isfinite(reach[0]) or math.isfinite(reach[1]):
        clipped = _clipped(saturated, commanded, tolerance)
        if _limit(setpoints, _twists(saturated, twists) if clipped else commands, reach):
            saturated = _clip(_wheel_speeds(setpoints, wheels), low, high)
    robots = commands.shape[0]
    if powers.shape[0] == 0:
        for i in range(robots):
            for j in range(2):
                final_rims[i, j] = rims[0, i, j] = saturated[i, j] * radius[i]
        return commanded, saturated
    substeps = powers.shape[0] - 1
    final = np.empty((robots, 2))
    for i in range(robots):
        for j in range(2):
            gap = speeds[i, j] - saturated[i, j]
            for step in range(substeps):
                mean = saturated[i, j] + gap * powers[step, i] * mean_gain[i]
                rims[step, i, j] = mean * radius[i]
            final[i, j] = saturated[i, j] + gap * powers[substeps, i]
            final_rims[i, j] = radius[i] * final[i, j]
    return commanded, final
