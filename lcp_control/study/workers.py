"""Where a study's batches run: here, in a local process pool, or on a Dask cluster.

A batch is a call ``function(part, robot, *extra)`` returning a list of rows. The robot is sent
to the workers once (pickled: Pinocchio serialises the model), so no worker parses its URDF
again. Batches are independent and deterministic, so where they run changes no number of a
row but its timings.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed

from lcp_control.core.exceptions import ParameterError
from lcp_control.model.robot import Robot


def run_parts(function: Callable[..., list], parts: Sequence[Sequence], robot: Robot,
              *extra: object, jobs: int = 1, scheduler: str | None = None) -> Iterator:
    """Yield the rows of ``function(part, robot, *extra)`` for every part, as the parts
    finish: in this process (``jobs`` = 1), in a ``spawn`` pool of ``jobs`` processes (a
    fresh interpreter per worker, safe with Pinocchio's threads and state), or on the Dask
    distributed scheduler at ``scheduler`` (``tcp://host:8786``, needs
    ``lcp-control[distributed]``)."""
    if not parts:
        return
    if scheduler is not None:
        yield from _dask(function, parts, robot, extra, scheduler)
    elif jobs <= 1:
        for part in parts:
            yield from function(part, robot, *extra)
    else:
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(jobs, len(parts)), mp_context=context) as pool:
            futures = [pool.submit(function, part, robot, *extra) for part in parts]
            try:
                for future in as_completed(futures):
                    yield from future.result()
            finally:
                for future in futures:
                    future.cancel()


def _dask(function: Callable[..., list], parts: Sequence[Sequence], robot: Robot,
          extra: tuple, scheduler: str) -> Iterator:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise ParameterError(
            "--scheduler needs Dask distributed: pip install 'lcp-control[distributed]'"
        ) from None
    try:
        client = Client(scheduler, timeout=10, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ParameterError(f"cannot reach the Dask scheduler {scheduler!r}: {exc}") from None
    with client:
        [shared] = client.scatter([robot], broadcast=True)
        futures = [client.submit(function, part, shared, *extra, pure=False) for part in parts]
        try:
            for future in dask_completed(futures, loop=client.loop):
                yield from future.result()
        finally:
            client.cancel(futures)
