"""Contacts between robots, the payload and obstacles, and what they do to the motion."""

import numpy as np

from hqp_env.world import Box, Circle, Compound, Contacts, World


def test_robot_driving_into_a_wall_is_stopped_and_reported():
    wall = Box((2.0, 0.0), (0.4, 4.0))
    world = World([(0.0, 0.0, 0.0)], obstacles=(Circle((0.0, 5.0), 0.5), wall))
    reports = [world.step([(0.5, 0.0)]).contacts for _ in range(80)]
    first = next(k for k, contacts in enumerate(reports) if contacts.count)
    assert all(contacts == Contacts() for contacts in reports[:first])
    assert all(contacts.robot_obstacle == ((0, 1),) for contacts in reports[first:])
    assert all(not contacts.payload_obstacle and not contacts.robot_robot for contacts in reports)
    # The robot's front (0.495 m ahead of its centre) stopped at the wall's face, x = 1.8 m,
    # give or take pymunk's allowed overlap.
    front = world.readout.poses[0, 0] + 0.495
    slop = world.space.collision_slop
    assert 1.8 - slop < front < 1.8 + 2 * slop
    assert 0.5 * world.dt * first > 1.8 - 0.495 - 0.05


def test_robot_touching_two_parts_of_a_compound_reports_it_once():
    corner = Compound((Box((2.0, 0.0), (0.4, 4.0)), Box((0.0, 0.8), (4.0, 0.4))))
    world = World([(0.8, 0.3, 0.0)], obstacles=(corner,))
    for _ in range(60):
        readout = world.step([(0.5, 0.3)])
    assert readout.contacts.robot_obstacle == ((0, 0),)


def test_payload_touching_an_obstacle_is_reported(square_poses):
    # A post on the formation's centre line: the plate, wider than the robots' rows, hits it.
    world = World(square_poses, obstacles=(Circle((2.5, 0.0), 0.2),), payload_mounted=True)
    reports = [world.step(np.tile((0.3, 0.0), (4, 1))).contacts for _ in range(80)]
    assert any(contacts.payload_obstacle == (0,) for contacts in reports)
    assert all(not contacts.robot_obstacle for contacts in reports)
    assert world.readout.payload_pose[0] + 0.5 * (2.0 + 2 * 0.3) < 2.3 + 0.01


def test_robots_driving_into_each_other_are_reported():
    world = World([(-1.5, 0.0, 0.0), (1.5, 0.1, np.pi), (0.0, 5.0, 0.0)])
    reports = [world.step([(0.4, 0.0), (0.4, 0.0), (0.0, 0.0)]).contacts for _ in range(60)]
    assert reports[0] == Contacts()
    assert reports[-1].robot_robot == ((0, 1),)
    assert all(not contacts.robot_obstacle for contacts in reports)
    gap = world.readout.poses[1, 0] - world.readout.poses[0, 0]
    assert 0.98 < gap < 1.0  # two half-lengths, 0.495 m each, minus the allowed slop


def test_contact_ends_when_the_robot_backs_away():
    world = World([(1.0, 0.0, 0.0)], obstacles=(Box((2.0, 0.0), (0.4, 4.0)),))
    for _ in range(30):  # 0.3 m to the wall, then pushing
        pushing = world.step([(0.3, 0.0)])
    assert pushing.contacts.robot_obstacle == ((0, 0),)
    reports = [world.step([(-0.3, 0.0)]).contacts for _ in range(10)]
    assert reports[0].robot_obstacle == ((0, 0),)  # still touching when the period began
    assert reports[-1] == Contacts()
