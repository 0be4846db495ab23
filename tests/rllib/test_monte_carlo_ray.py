"""Monte Carlo as Ray tasks (--ray-address): the serial run's files, bit for bit."""

import json

import pytest

pytest.importorskip(
    "ray", reason="needs the rllib extra: install with make rllib; run by make test-rllib"
)


def test_ray_tasks_write_the_serial_runs_files(ray_session, tiny_monte_carlo):
    import ray

    serial, serial_table = tiny_monte_carlo("serial")
    # "local" with the session's Ray already initialised: the tasks run on it, left running.
    on_ray, on_ray_table = tiny_monte_carlo("ray", "--ray-address", "local")
    assert ray.is_initialized()
    assert [run["seed"] for run in on_ray["controllers"]["weighted_qp"]["runs"]] == [4, 5, 6]
    assert on_ray == serial
    assert json.dumps(on_ray) == json.dumps(serial), "same keys in the same order, same bits"
    assert serial_table == on_ray_table
