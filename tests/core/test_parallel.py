import os

import numpy as np
import pytest

from spotcal.core.parallel import cores, fork_map


def pid_and_square(x):
    return os.getpid(), x * x


def test_forked_pieces_come_back_in_order_from_other_processes():
    with cores(2):
        found = fork_map(pid_and_square, range(9))
    assert [square for _, square in found] == [x * x for x in range(9)]
    assert os.getpid() not in {pid for pid, _ in found}


def test_one_core_or_one_item_stays_in_this_process():
    assert {pid for pid, _ in fork_map(pid_and_square, range(3))} == {os.getpid()}
    with cores(2):
        assert fork_map(pid_and_square, [4]) == [(os.getpid(), 16)]


def test_a_closure_over_data_runs_forked_and_a_worker_forks_no_workers():
    data = np.arange(6.0)

    def nested(i):
        return os.getpid(), {pid for pid, _ in fork_map(pid_and_square, range(3))}, data[i] * 2

    with cores(2):
        found = fork_map(nested, range(6))
    assert [twice for _, _, twice in found] == list(data * 2)
    assert all(inner == {pid} for pid, inner, _ in found)


def test_a_piece_raises_as_it_raised_and_the_setting_is_restored():
    def fails(x):
        if x == 3:
            raise ValueError("three")
        return x

    with cores(2), pytest.raises(ValueError, match="three"):
        fork_map(fails, range(5))
    assert {pid for pid, _ in fork_map(pid_and_square, range(3))} == {os.getpid()}
