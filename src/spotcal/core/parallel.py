"""A job's independent pieces on the job's cores: `fork_map` runs a function over items in forked
worker processes, as many as `cores` allows (set by the stage from its rule's ``threads:``).

Processes, not threads: the pieces (a leave-one-pose-out refit, a figure) are many small numpy
calls that hold the GIL. Forked, so the workers start with the parent's modules and data and the
function may be any closure; only the items' indices go out and the results come back pickled.
Each result is the one the function gives in this process, in the items' order, so a job's
numbers do not depend on its cores.
"""

from __future__ import annotations

import math
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager

_cores = 1
_task: tuple = ()  # (function, items) of the running `fork_map`, which the forked workers inherit
CHUNKS_PER_WORKER = 4  # pieces differ in cost (a refit that needs more Newton steps): smaller chunks even them out


@contextmanager
def cores(count: int):
    """`fork_map` with up to ``count`` worker processes inside the block (1: in this process)."""
    global _cores
    before, _cores = _cores, max(1, int(count))
    try:
        yield
    finally:
        _cores = before


def fork_map(function, items) -> list:
    """``[function(item) for item in items]``, split over up to `cores` forked processes; in this
    process where there is one core, one item, or inside a worker (no worker forks workers). An
    exception a piece raises is raised here, as the piece raised it."""
    global _task
    items = list(items)
    workers = min(_cores, len(items))
    if workers <= 1:
        return [function(item) for item in items]
    _task = (function, items)
    chunk = math.ceil(len(items) / (workers * CHUNKS_PER_WORKER))
    try:
        with ProcessPoolExecutor(workers, multiprocessing.get_context("fork"), initializer=_in_worker) as pool:
            return list(pool.map(_piece, range(len(items)), chunksize=chunk))
    finally:
        _task = ()


def _in_worker() -> None:
    global _cores
    _cores = 1


def _piece(index: int):
    function, items = _task
    return function(items[index])
