"""Where sweep tasks run: a local process pool (default) or a Dask cluster.

Both call :func:`sweeps.tasks.run_sample_task` and hand each result to a
callback in the coordinating process as soon as it arrives (in completion
order; results are sorted when the tables are written, so the executor and
the worker count never change the tables).

- Local pool: ``spawn``-started processes (a clean Mitsuba per worker),
  recycled every ``recycle_every`` tasks because Mitsuba's memory grows with
  repeated scene loads (mitsuba3 #1890, #954). It is a
  :class:`concurrent.futures.ProcessPoolExecutor` (``multiprocessing.Pool``
  waits forever for a worker that was killed). A worker that dies (kill -9,
  the OOM killer, a segfault) breaks the pool: the samples it had in flight
  come back as failed (a rerun retries them) and a fresh pool runs the rest.
  Workers ignore SIGINT (the coordinator stops them) and exit as soon as the
  coordinator is gone (``PR_SET_PDEATHSIG`` on Linux, plus a watchdog thread
  polling the parent pid).
- Dask: ``scheduler`` joins a running cluster (the output folder must be on a
  filesystem every worker sees); ``local_workers`` starts a LocalCluster of
  single-threaded worker processes with no dashboard. Workers are restarted
  by their nanny when they exceed their memory limit.
"""

from __future__ import annotations

import concurrent.futures as cf
import ctypes
import multiprocessing as mp
import os
import signal
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures.process import BrokenProcessPool

from scenes.spec import SceneSpec
from sweeps.dataset import sample_id
from sweeps.tasks import SampleResult, SampleTask, run_sample_task

OnResult = Callable[[SampleResult], None]

WORKER_DIED = (
    "the worker process died while this sample was in flight (killed, out of memory "
    "or crashed); rerun to retry"
)
#: Seconds between two checks of the watchdog thread in each worker.
WATCHDOG_PERIOD_S = 0.5
_PR_SET_PDEATHSIG = 1


def _task_id(task: SampleTask) -> str:
    return sample_id(SceneSpec.from_json(task.spec_json))


def _exit_if_orphaned(parent_pid: int) -> None:
    while True:
        if os.getppid() != parent_pid:
            os._exit(1)
        time.sleep(WATCHDOG_PERIOD_S)


def init_worker(parent_pid: int) -> None:
    """Worker start-up: leave SIGINT to the coordinator; die when the coordinator dies."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:  # Linux: the kernel sends SIGKILL when the parent goes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)
    threading.Thread(target=_exit_if_orphaned, args=(parent_pid,), daemon=True).start()


def _stop(pool: cf.ProcessPoolExecutor) -> None:
    """Kill the pool's workers now (interrupt, error) and release the pool."""
    for proc in list(getattr(pool, "_processes", {}).values()):
        if proc.is_alive():
            proc.kill()
    pool.shutdown(wait=False, cancel_futures=True)


def _run_pool(
    queue: deque[SampleTask], workers: int, recycle_every: int, on_result: OnResult
) -> None:
    """Run tasks from ``queue`` until it is empty or the pool breaks (a worker died)."""
    pool = cf.ProcessPoolExecutor(
        max_workers=workers,
        mp_context=mp.get_context("spawn"),
        max_tasks_per_child=recycle_every,
        initializer=init_worker,
        initargs=(os.getpid(),),
    )
    in_flight: dict[cf.Future, SampleTask] = {}
    broken = False
    try:
        while in_flight or (queue and not broken):
            while queue and not broken and len(in_flight) < workers:
                task = queue.popleft()
                try:
                    in_flight[pool.submit(run_sample_task, task)] = task
                except BrokenProcessPool:
                    queue.appendleft(task)
                    broken = True
            done, _ = cf.wait(list(in_flight), timeout=1.0, return_when=cf.FIRST_COMPLETED)
            for future in done:
                task = in_flight.pop(future)
                try:
                    result = future.result()
                except BrokenProcessPool:
                    broken = True
                    result = SampleResult(_task_id(task), None, error=WORKER_DIED)
                on_result(result)
    except BaseException:
        _stop(pool)
        raise
    pool.shutdown(wait=True)


def run_local(
    tasks: Sequence[SampleTask], workers: int, recycle_every: int, on_result: OnResult
) -> None:
    """Run tasks in a pool of ``workers`` spawned processes (a fresh pool after a death).

    At most ``workers`` tasks are in flight, so a dead worker fails at most
    that many samples; each task runs once per call.
    """
    queue = deque(tasks)
    while queue:
        _run_pool(queue, max(1, min(workers, len(queue))), recycle_every, on_result)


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
        task_of = dict(zip(futures, tasks))
        for future in as_completed(futures):
            try:
                result = future.result()
            except Exception as err:  # KilledWorker: the task killed its workers
                result = SampleResult(
                    _task_id(task_of[future]), None, error=f"{type(err).__name__}: {err}"
                )
            on_result(result)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
