"""Exercise 2: dots numbered by their polar angle about the plate centre (thesis eq. 5-7)."""

import numpy as np


def number_dots(red_px, greens_px):
    points = np.vstack([red_px, greens_px])
    offset = points - points.mean(axis=0)
    # image v points down: counter-clockwise seen from the camera is increasing atan2(-v, u)
    theta_hat = np.arctan2(-offset[:, 1], offset[:, 0])  # eq. 6
    theta = np.mod(theta_hat[1:] - theta_hat[0], 2 * np.pi)  # eq. 7, relative to the red dot
    return np.argsort(theta)
