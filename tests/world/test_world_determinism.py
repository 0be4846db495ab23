"""Two runs with the same inputs and seeds give bit-identical readouts."""

import dataclasses

import numpy as np

from hqp_env.world import Box, Circle, Compound, Disturbances, World

OBSTACLES = (
    Circle((3.0, 0.4), 0.5),
    Box((1.0, 3.0), (1.0, 0.6), 0.4),
    Compound.u_shape((6.0, -1.0), width=2.5, depth=1.5, thickness=0.3, angle=np.pi),
)


def rollout(square_poses: np.ndarray, seed: int) -> list:
    """A run with contacts, disturbances, noise and a payload mounted half-way."""
    world = World(
        square_poses,
        obstacles=OBSTACLES,
        disturbances=Disturbances(
            actuator_lag=(0.1, 0.0, 0.05, 0.2),
            wheel_radius_ratio=(1.0, 1.05, 0.95, 1.0),
            traction_scale=0.8,
        ),
    )
    commands_rng = np.random.default_rng(seed)
    noise_rng = np.random.default_rng(seed + 1)
    record = []
    for k in range(120):
        if k == 30:
            world.mount_payload()
        commands = np.column_stack(
            (commands_rng.uniform(0.0, 0.8, 4), commands_rng.uniform(-1.0, 1.0, 4))
        )
        readout = world.step(commands)
        observed = world.observed_poses(noise_rng, 0.034, 0.01)
        record.append((readout, observed, world.sense(2.0, poses=observed)))
    return record


def flatten(record: list) -> list:
    values = []
    for readout, observed, sensed in record:
        for field in dataclasses.fields(readout):
            values.append(getattr(readout, field.name))
        values.append(observed)
        for proximity in (sensed.individual, sensed.team):
            values += [proximity.points, proximity.distances, proximity.normals, proximity.owners]
    return values


def test_same_inputs_give_bit_identical_readouts(square_poses):
    first, second = flatten(rollout(square_poses, 11)), flatten(rollout(square_poses, 11))
    assert len(first) == len(second)
    for a, b in zip(first, second, strict=True):
        if isinstance(a, np.ndarray):
            assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
        else:
            assert a == b


def test_the_run_exercises_contacts_and_a_different_seed_changes_it(square_poses):
    record = rollout(square_poses, 11)
    assert any(readout.contacts.count for readout, _, _ in record)
    assert any(len(sensed.individual) for _, _, sensed in record)
    other = rollout(square_poses, 12)
    assert not np.array_equal(record[-1][0].poses, other[-1][0].poses)
