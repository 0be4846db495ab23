r"""The numbers of :class:`~hqp_env.envs.observation.Features`, computed in one compiled call.

Planar vectors are complex numbers x + iy here, so that R(ψ)ᵀ v, a vector in the formation
frame F, is v e^{-iψ}; :mod:`hqp_env.envs.observation` documents every feature and its unit.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from hqp_env.common.kernel_types import IN1, IN2, INDEX1, OUT1, OUT2

__all__ = ["fill_values"]


@numba.njit(cache=True)
def _fill_slots(distances, normals, owners, to_frame, sensor_range, slots, start, filled, values):
    """Write each query point's k nearest readings (nearest first) as slots.

    A reading's slot is (π R(ψ)ᵀ(-n_o), π) with π = 1 - d_o / ρ; a tie in d_o keeps the
    readings' order.

    Args:
        distances: d_o of the readings [m], (m,).
        normals: n_o of the readings, (m, 2).
        owners: the query point of each reading, (m,).
        to_frame: e^{-iψ}.
        sensor_range: ρ [m].
        slots: k, slots per query point.
        start: where query point 0's first slot starts in ``values``.
        filled: slots already filled per query point (updated).
        values: the flat feature vector (written).
    """
    for index in np.argsort(distances, kind="mergesort"):
        query = owners[index]
        rank = filled[query]
        if rank == slots:
            continue
        filled[query] = rank + 1
        nearness = 1.0 - distances[index] / sensor_range
        towards = complex(-normals[index, 0], -normals[index, 1]) * to_frame * nearness
        at = start + (query * slots + rank) * 3
        values[at] = towards.real
        values[at + 1] = towards.imag
        values[at + 2] = nearness


_SIGNATURE = numba.types.void(
    IN2,  # points
    IN1,  # pose
    IN2,  # poses
    IN2,  # velocities
    IN2,  # commands
    IN1,  # pins
    IN2,  # desired
    IN1,  # units
    IN1,  # robot_distances
    IN2,  # robot_normals
    INDEX1,  # robot_owners
    IN1,  # team_distances
    IN2,  # team_normals
    IN1,  # target
    numba.float64,  # stage
    numba.intp,  # slots
    OUT1,  # values
    OUT2,  # positions
)


@numba.njit(_SIGNATURE, cache=True)  # one signature: any strides, read-only inputs
def fill_values(
    points,
    pose,
    poses,
    velocities,
    commands,
    pins,
    desired,
    units,
    robot_distances,
    robot_normals,
    robot_owners,
    team_distances,
    team_normals,
    target,
    stage,
    slots,
    values,
    positions,
):
    """Fill the flat feature vector and the offset points in F.

    Args:
        points: true offset points p_i [m], (n, 2).
        pose: the formation pose (x_c, y_c, ψ) [m, m, rad], (3,).
        poses: robot poses (x, y, θ), (n, 3).
        velocities: robot velocities (ẋ, ẏ, θ̇), (n, 3).
        commands: the HQP's (v_i, ω_i), (n, 2) (zeros without one).
        pins: pin forces F_i [N], (n,) (zeros before mounting).
        desired: desired places q_i - q̄ [m], (n, 2).
        units: (e^{-iψ_ref} real, imag, 1/v_max, 1/ω_max for the turn rate, 1/v_max and
            1/ω_max for the command, 1/force unit, 1/error unit, sensor range ρ [m],
            goal unit [m]), (10,).
        robot_distances: d_o of the robots' readings [m], (m,).
        robot_normals: n_o of the robots' readings, (m, 2).
        robot_owners: their robots, (m,).
        team_distances: d_o of the centroid's readings [m], (m_c,).
        team_normals: n_o of the centroid's readings, (m_c, 2).
        target: the target (x, y, ψ_t) [m, m, rad] and 1.0, or four zeros without one.
        stage: 1.0 in S2, 0.0 in S1.
        slots: k, obstacle slots per query point.
        values: the output, (10 n + 3 k (n + 1) + 5,).
        positions: the output R(ψ)ᵀ (p_i - p_c) [m], (n, 2).
    """
    n = points.shape[0]
    to_frame = complex(math.cos(pose[2]), -math.sin(pose[2]))
    centre = complex(pose[0], pose[1])
    heading_factor = to_frame * complex(units[0], units[1])
    velocity_factor = to_frame * complex(units[2], 0.0)
    for i in range(n):
        offset = (complex(points[i, 0], points[i, 1]) - centre) * to_frame
        positions[i, 0], positions[i, 1] = offset.real, offset.imag
        heading = complex(math.cos(poses[i, 2]), math.sin(poses[i, 2])) * heading_factor
        velocity = complex(velocities[i, 0], velocities[i, 1]) * velocity_factor
        row = values[10 * i : 10 * i + 10]
        row[0] = (offset.real - desired[i, 0]) * units[7]
        row[1] = (offset.imag - desired[i, 1]) * units[7]
        row[2], row[3] = heading.real, heading.imag
        row[4], row[5] = velocity.real, velocity.imag
        row[6] = velocities[i, 2] * units[3]
        row[7] = commands[i, 0] * units[4]
        row[8] = commands[i, 1] * units[5]
        row[9] = pins[i] * units[6]
    start = 10 * n
    goal = start + (n + 1) * slots * 3
    values[start:goal] = 0.0
    filled = np.zeros(n + 1, dtype=np.int64)
    _fill_slots(
        robot_distances,
        robot_normals,
        robot_owners,
        to_frame,
        units[8],
        slots,
        start,
        filled,
        values,
    )
    _fill_slots(
        team_distances,
        team_normals,
        np.full(team_distances.shape[0], n, dtype=np.int64),
        to_frame,
        units[8],
        slots,
        start,
        filled,
        values,
    )
    if target[3] == 1.0:
        along = (complex(target[0], target[1]) - centre) * to_frame / units[9]
        heading_error = target[2] - pose[2]
        values[goal], values[goal + 1] = along.real, along.imag
        values[goal + 2], values[goal + 3] = math.cos(heading_error), math.sin(heading_error)
    else:
        values[goal : goal + 4] = 0.0
    values[goal + 4] = stage
