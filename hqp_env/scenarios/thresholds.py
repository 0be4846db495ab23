r"""S1/S2 switch thresholds that suit localisation noise.

The controller switches stages on the formation error it sees, ||d - d*|| of the noisy
offset points. With independent position noise of standard deviation σ on each offset
point, each of the m = n(n - 1)/2 inter-distance errors gets a standard deviation of about
√2 σ, so a perfect formation is seen with ||d - d*|| ≈ √(2m) σ. A heading error δθ moves an
offset point by l δθ (l the offset length), so σ = √(σ_p² + (l σ_θ)²). The thresholds

    carry_threshold = 1.3 √(2m) σ,    reform_threshold = 3 √(2m) σ

let the switch to S2 happen within a few steps once formed, and keep the noise alone from
throwing the team back to S1. For n = 4 and σ = 0.034 m they are 0.153 / 0.353 m, the
``experiment`` scenario's own 0.15 / 0.35 m. The paper's 0.02 m, without noise, would never
be seen under such noise (0.12 m for n = 4).

A noisy :class:`~hqp_env.scenarios.Scenario` whose ``controller`` settings give neither
threshold takes these (never below the defaults, :attr:`Scenario.params`); the environments
raise a scenario's thresholds to them when their noise keywords set the noise.
"""

from __future__ import annotations

import math

from hqp_env.common.params import ControllerParams
from hqp_env.scenarios.noise import Noise

__all__ = ["CARRY_NOISE_RATIO", "REFORM_NOISE_RATIO", "noise_thresholds", "raised_thresholds"]

CARRY_NOISE_RATIO = 1.3
"""carry_threshold / (√(2m) sigma) of the noise rule (*ours*, module doc)."""
REFORM_NOISE_RATIO = 3.0
"""reform_threshold / (√(2m) sigma) of the noise rule (*ours*, module doc)."""


def noise_thresholds(n: int, noise: Noise, offset_length: float) -> tuple[float, float]:
    """(carry, reform) thresholds [m] that suit localisation noise (module doc).

    Args:
        n: robot count; m = n(n - 1)/2 inter-distances.
        noise: the localisation noise (σ_p [m], σ_θ [rad]).
        offset_length: l [m].

    Returns:
        (1.3 √(2m) σ, 3 √(2m) σ) with σ = √(σ_p² + (l σ_θ)²).
    """
    sigma = math.hypot(noise.position_std, offset_length * noise.heading_std)
    seen = math.sqrt(n * (n - 1)) * sigma  # √(2m) σ
    return CARRY_NOISE_RATIO * seen, REFORM_NOISE_RATIO * seen


def raised_thresholds(
    params: ControllerParams, n: int, noise: Noise, offset_length: float
) -> dict[str, float]:
    """``params``' thresholds raised to at least :func:`noise_thresholds`, by field name."""
    carry, reform = noise_thresholds(n, noise, offset_length)
    return {
        "carry_threshold": max(params.carry_threshold, carry),
        "reform_threshold": max(params.reform_threshold, reform),
    }
