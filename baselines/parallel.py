"""Many evaluation runs at once: serially here, in local processes, or as Ray tasks.

:func:`run_all` runs a sequence of :class:`~baselines.runs.RunSpec` and returns their
metrics in the order of the specs, whatever order they finish in:

- by default one after the other in this process;
- with ``workers=K``, in K local processes (:class:`~concurrent.futures.ProcessPoolExecutor`,
  *spawn* context: forking a process that has threads, such as tqdm's monitor, OpenBLAS's
  pool or numba's threading layer, is unsafe; a spawned worker loads the numba kernels from
  their on-disk cache);
- with ``ray_address``, as Ray tasks on the cluster there (only where ray is importable: the
  rllib venv, ``make rllib``). ``"auto"`` or ``"HOST:6379"`` joins a running cluster (``ray
  start --head``), ``"local"`` starts a new Ray on this machine's cores for the call, and a
  Ray already initialised in this process (a notebook's, a test's) is used as it is and left
  running.

Every worker, process or Ray task, uses one BLAS thread (:data:`THREAD_VARIABLES` set to 1 in
its environment before numpy loads): K workers on K cores, without oversubscription. A run
depends only on its spec (its scenario carries its seed), so the metrics are those of the
serial run bit for bit, except ``median_control_step_us``, which is wall-clock: a measurement
of the machine, different in every run, and larger when workers share the cores. On a
cluster that holds for nodes with the same library builds on the same kind of CPU (OpenBLAS
picks its kernels by CPU); the tests check it on one machine.
"""

from __future__ import annotations

import contextlib
import importlib.util
import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any

from baselines.runs import RunSpec, execute
from hqp_env.world.specs import check_count

__all__ = ["THREAD_VARIABLES", "check_backend", "ray_available", "run_all", "run_metrics"]

THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
"""Environment variables that set the BLAS threads when numpy loads; 1 in every worker."""

_SINGLE_THREAD = dict.fromkeys(THREAD_VARIABLES, "1")


def run_metrics(spec: RunSpec) -> dict[str, Any]:
    """The metrics of one run (:func:`~baselines.runs.execute`): what a worker sends back."""
    return execute(spec).metrics


def ray_available() -> bool:
    """Whether ray can be imported here (it is not imported)."""
    return importlib.util.find_spec("ray") is not None


def check_backend(workers: int | None, ray_address: str | None) -> None:
    """Raise ValueError for a worker count below 1, both backends at once, or a missing ray.

    Args:
        workers: local processes (``None``: this process).
        ray_address: a Ray address (``None``: no Ray).
    """
    if workers is not None:
        check_count(workers, "the worker count", hint="1 runs serially in this process")
        if ray_address is not None:
            raise ValueError(
                "workers (local processes) and ray_address (Ray tasks) exclude each other; "
                "give one of them"
            )
    if ray_address is not None and not ray_available():
        raise ValueError(
            "ray_address needs ray, which this Python cannot import: build the rllib venv "
            "(make rllib) and run with .venv-rllib/bin/python"
        )


def _ignore(spec: RunSpec) -> None:
    """An ``on_done`` that does nothing."""


def run_all(
    specs: Sequence[RunSpec],
    *,
    workers: int | None = None,
    ray_address: str | None = None,
    on_done: Callable[[RunSpec], None] = _ignore,
) -> list[dict[str, Any]]:
    """The metrics of every spec, in the order of ``specs``.

    Args:
        specs: the runs.
        workers: run in this many local processes; ``None`` or 1: serially in this process.
        ray_address: run as Ray tasks on the cluster at this address (the module docstring:
            ``"auto"``, ``"HOST:6379"``, ``"local"``); not with ``workers``.
        on_done: called with each spec as its run finishes, in the order they finish (a
            progress bar).

    Raises:
        ValueError: from :func:`check_backend`, before any run; from a run
            (:func:`~baselines.runs.execute`).
        ConnectionError: when no Ray cluster answers at ``ray_address``.
    """
    check_backend(workers, ray_address)
    if ray_address is not None:
        return _on_ray(specs, ray_address, on_done)
    if workers is not None and workers > 1 and len(specs) > 1:
        return _in_processes(specs, workers, on_done)
    results = []
    for spec in specs:
        results.append(run_metrics(spec))
        on_done(spec)
    return results


@contextlib.contextmanager
def _environment(variables: dict[str, str]) -> Iterator[None]:
    """``os.environ`` with ``variables`` set (what a process started meanwhile inherits)."""
    saved = {name: os.environ.get(name) for name in variables}
    os.environ.update(variables)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _in_processes(
    specs: Sequence[RunSpec], workers: int, done: Callable[[RunSpec], None]
) -> list[dict[str, Any]]:
    """:func:`run_all` in ``workers`` spawned processes, one BLAS thread each."""
    results: dict[int, dict[str, Any]] = {}
    with _environment(_SINGLE_THREAD):
        pool = ProcessPoolExecutor(
            max_workers=min(workers, len(specs)), mp_context=multiprocessing.get_context("spawn")
        )
        try:
            index = {pool.submit(run_metrics, spec): i for i, spec in enumerate(specs)}
            for future in as_completed(index):
                results[index[future]] = future.result()
                done(specs[index[future]])
        finally:  # after a failure, the runs not yet started are dropped
            pool.shutdown(cancel_futures=True)
    return [results[i] for i in range(len(specs))]


@contextlib.contextmanager
def _ray_session(address: str) -> Iterator[Any]:
    """The ray module, initialised at ``address`` unless it already was; shut down after."""
    import ray

    if ray.is_initialized():
        yield ray
        return
    if address == "local":
        ray.init(address="local", include_dashboard=False)
    else:
        ray.init(address=address)
    try:
        yield ray
    finally:
        ray.shutdown()


def _on_ray(
    specs: Sequence[RunSpec], address: str, done: Callable[[RunSpec], None]
) -> list[dict[str, Any]]:
    """:func:`run_all` as one Ray task per spec (one CPU and one BLAS thread each)."""
    results: dict[int, dict[str, Any]] = {}
    with _ray_session(address) as ray:
        task = ray.remote(num_cpus=1, runtime_env={"env_vars": _SINGLE_THREAD})(run_metrics)
        index = {task.remote(spec): i for i, spec in enumerate(specs)}
        pending = list(index)
        while pending:
            finished, pending = ray.wait(pending, num_returns=1)
            results[index[finished[0]]] = ray.get(finished[0])
            done(specs[index[finished[0]]])
    return [results[i] for i in range(len(specs))]
