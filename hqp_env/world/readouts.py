"""What the world reports after every control step (arrays are read-only)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from hqp_env.common.frozen import unchecked
from hqp_env.common.proximity import Proximity

__all__ = ["Contacts", "Readout", "SensorReadings"]


@dataclass(frozen=True)
class Contacts:
    """Pairs of bodies that touched at some substep of the last control period, sorted.

    Attributes:
        robot_obstacle: (robot index, obstacle index) pairs.
        payload_obstacle: obstacle indices the payload touched.
        robot_robot: (i, j) robot index pairs with i < j.
    """

    robot_obstacle: tuple[tuple[int, int], ...] = ()
    payload_obstacle: tuple[int, ...] = ()
    robot_robot: tuple[tuple[int, int], ...] = ()

    @property
    def count(self) -> int:
        """Number of touching pairs of all kinds."""
        return len(self.robot_obstacle) + len(self.payload_obstacle) + len(self.robot_robot)


@dataclass(frozen=True)
class Readout:
    """The state of the world at the end of a control step.

    Attributes:
        time: simulated time [s], step count times the control period.
        poses: robot centre poses (x, y, θ) [m, m, rad], shape (n, 3); θ is continuous (not
            wrapped).
        velocities: robot centre velocities (ẋ, ẏ, θ̇) [m/s, m/s, rad/s], shape (n, 3).
        payload_pose: plate centre pose (x, y, ψ) [m, m, rad], shape (3,); ``None`` before the
            payload is mounted.
        pin_forces: magnitude of each robot's payload pin force [N] in the period's last
            substep, |impulse| / h, shape (n,); ``None`` before mounting. In the
            over-constrained chain of pins its value depends on the solver iterations and the
            substeps, which the world keeps fixed.
        lateral_slip: velocity of each robot centre across its heading [m/s], shape (n,),
            -ẋ sin θ + ẏ cos θ (positive to the left); 0 for a perfect unicycle.
        wheel_speeds_commanded: (ω_l, ω_r) [rad/s] of the commands before saturation, (n, 2).
        wheel_speeds_achieved: (ω_l, ω_r) [rad/s] the wheels turn at the end of the period,
            after saturation and actuator lag, (n, 2): the wheels' own rotation (what an
            encoder reads), not the ground speed of their contact points divided by r. The
            contact points move at ρ r ω - ``wheel_slip`` along the heading (ρ r the actual
            radius).
        contacts: the pairs that touched during the period.
        wheel_slip: longitudinal slip speed of each wheel at the end of the period, (left,
            right) [m/s], (n, 2): rim speed ρ r ω (actual radius ρ r) minus the ground speed
            of the contact point along the heading. Its force is k times it, saturated at
            half the traction limit (:mod:`hqp_env.world.robots`); it stays near 0 while
            the robot follows its wheels and grows when something holds it back. ``None``
            only in readouts built by hand.
    """

    time: float
    poses: np.ndarray
    velocities: np.ndarray
    payload_pose: np.ndarray | None
    pin_forces: np.ndarray | None
    lateral_slip: np.ndarray
    wheel_speeds_commanded: np.ndarray
    wheel_speeds_achieved: np.ndarray
    contacts: Contacts
    wheel_slip: np.ndarray | None = None

    def __post_init__(self) -> None:
        _freeze(self)

    @classmethod
    def of_read_only(cls, **fields: Any) -> Readout:
        """A readout of arrays that are all read-only already (the world's, every period).

        The same instance as ``Readout(**fields)``, without the frozen dataclass's
        ``object.__setattr__`` calls and the flag changes (:func:`hqp_env.common.frozen.unchecked`):
        about 4.6 µs saved a period, 9 % of a world step (``benchmarks/construction.py``).
        """
        return unchecked(cls, **fields)


def _freeze(readout: Readout) -> None:
    """Make a readout's arrays read-only."""
    for value in (
        readout.poses,
        readout.velocities,
        readout.payload_pose,
        readout.pin_forces,
        readout.lateral_slip,
        readout.wheel_speeds_commanded,
        readout.wheel_speeds_achieved,
        readout.wheel_slip,
    ):
        if value is not None:
            value.setflags(write=False)


@dataclass(frozen=True)
class SensorReadings:
    """Obstacle readings from the offset points and from their centroid.

    Attributes:
        individual: readings from every robot's offset point p_i, owners = robot index; at
            most one per (robot, obstacle).
        team: readings from the centroid p_c = (1/n) Σ p_i, without owners; at most one per
            obstacle.
    """

    individual: Proximity
    team: Proximity
