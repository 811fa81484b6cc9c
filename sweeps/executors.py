"""Where sweep tasks run: a local process pool (default) or a Dask cluster.

Both call :func:`sweeps.tasks.run_sample_task` and hand each result to a
callback in the coordinating process as soon as it arrives (in completion
order; results are sorted when the tables are written, so the executor and
the worker count never change the tables).

- Local pool: ``spawn``-started processes (a clean Mitsuba per worker),
  recycled every ``recycle_every`` tasks because Mitsuba's memory grows with
  repeated scene loads (mitsuba3 #1890, #954).
- Dask: ``scheduler`` joins a running cluster (the output folder must be on a
  filesystem every worker sees); ``local_workers`` starts a LocalCluster of
  single-threaded worker processes with no dashboard. Workers are restarted
  by their nanny when they exceed their memory limit.
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable, Sequence

from sweeps.tasks import SampleResult, SampleTask, run_sample_task

OnResult = Callable[[SampleResult], None]


def run_local(
    tasks: Sequence[SampleTask], workers: int, recycle_every: int, on_result: OnResult
) -> None:
    """Run tasks in a pool of ``workers`` spawned processes."""
    if not tasks:
        return
    ctx = mp.get_context("spawn")
    pool = ctx.Pool(processes=min(workers, len(tasks)), maxtasksperchild=recycle_every)
    try:
        for result in pool.imap_unordered(run_sample_task, tasks, chunksize=1):
            on_result(result)
        pool.close()
    except BaseException:
        pool.terminate()
        raise
    finally:
        pool.join()


def run_dask(
    tasks: Sequence[SampleTask],
    on_result: OnResult,
    scheduler: str | None = None,
    local_workers: int | None = None,
) -> None:
    """Run tasks on Dask: join ``scheduler`` or start ``local_workers`` processes."""
    if not tasks:
        return
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError as err:
        raise RuntimeError("Dask is not installed: pip install 'dask[distributed]'") from err
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=local_workers or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        )
        client = Client(cluster)
    else:
        try:
            client = Client(scheduler, timeout="20s")
        except OSError as err:
            raise RuntimeError(f"cannot reach the Dask scheduler at {scheduler}: {err}") from None
    try:
        futures = client.map(run_sample_task, list(tasks), pure=False)
        for future in as_completed(futures):
            on_result(future.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
