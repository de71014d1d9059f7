"""Exercise 3: the frames of one pose combined with weights q = 1/g (thesis eq. 33-34)."""

import numpy as np


def weighted_position(xyz_m, g):
    q = 1.0 / np.asarray(g, float)  # eq. 33
    xyz = (q[:, None] * np.asarray(xyz_m, float)).sum(axis=0) / q.sum()  # eq. 34
    return xyz, float(np.max(g))
