"""A local dask.distributed cluster for sweeps (dask and distributed are pinned in
environment.txt)::

    from bowlib.cluster import local_cluster
    from bowlib.sweep import sweep

    with local_cluster(workers=2) as client:
        result = sweep(designs, arrows, executor=client.get_executor())

For a real cluster, pass ``Client("scheduler-address:8786").get_executor()`` to the sweep
instead.

One setting differs from distributed's defaults: its nanny starts every worker with
``MALLOC_TRIM_THRESHOLD_=65536``, which makes glibc hand freed memory back to the system early;
the detailed model's integrator allocates many short-lived arrays per step.  :func:`local_cluster`
leaves glibc's default threshold.  The gain is small: in one alternating measurement (200 shots
of the benchmark sweep, three times each, on the project's shared two-core machine) the workers
used 2.3–2.5 s of CPU time with distributed's setting and 2.1–2.3 s without it.  With it, the
sweep on two dask workers is as fast as on the default two-process pool
(``python -m bowlib.bench --only dask``).
"""

from __future__ import annotations

import logging
from contextlib import contextmanager

__all__ = ["local_cluster"]


@contextmanager
def local_cluster(workers: int = 2, threads_per_worker: int = 1, processes: bool = True):
    """A :class:`distributed.LocalCluster` of ``workers`` processes (no dashboard, quiet logs)
    and its :class:`distributed.Client`, closed on leaving the ``with`` block.

    Yields
    ------
    distributed.Client
        ``client.get_executor()`` is a :class:`concurrent.futures.Executor` for
        :func:`bowlib.sweep.sweep`.
    """
    if workers < 1:
        raise ValueError(f"workers: must be at least 1, got {workers}")
    if threads_per_worker < 1:
        raise ValueError(f"threads_per_worker: must be at least 1, got {threads_per_worker}")
    import dask
    from distributed import Client, LocalCluster
    env = {k: v for k, v in dask.config.get("distributed.nanny.pre-spawn-environ", {}).items()
           if k != "MALLOC_TRIM_THRESHOLD_"}
    with dask.config.set({"distributed.nanny.pre-spawn-environ": env}):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=threads_per_worker,
                               processes=processes, dashboard_address=None,
                               silence_logs=logging.ERROR)
    try:
        client = Client(cluster)
    except BaseException:
        cluster.close()
        raise
    try:
        yield client
    finally:
        client.close()
        cluster.close()
