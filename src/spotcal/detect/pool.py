"""Frames decoded and detected on a job's threads (OpenCV and libpng release the GIL)."""

from __future__ import annotations

from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager

import cv2


@contextmanager
def frame_pool(threads: int) -> Iterator[ThreadPoolExecutor | None]:
    """A pool of ``threads`` threads, one frame each at a time, with OpenCV on one thread meanwhile
    (its own threads would only compete with the pool's for the job's cores); None for one thread,
    where OpenCV keeps the threads it has. Pending frames are cancelled on leaving."""
    threads = max(1, int(threads))
    if threads == 1:
        yield None
        return
    before = cv2.getNumThreads()
    pool = ThreadPoolExecutor(threads, thread_name_prefix="frame")
    cv2.setNumThreads(1)
    try:
        yield pool
    finally:
        pool.shutdown(cancel_futures=True)
        cv2.setNumThreads(before)
