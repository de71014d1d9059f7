"""Controller rotation conventions (spotcal.core.rotations): each on a rotation whose matrix is known."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from spotcal.core.rotations import CONVENTIONS, from_matrices, to_matrices

RZ90 = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
RX90 = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0.0]])


@pytest.mark.parametrize(
    "convention, values, matrix",
    [
        ("kuka-abc", [90, 0, 0], RZ90),  # A turns about Z
        ("kuka-abc", [0, 0, 90], RX90),  # C about X''
        ("zyx-deg", [90, 0, 0], RZ90),
        ("rpy-deg", [90, 0, 0], RX90),  # roll about the fixed x axis
        ("rpy-rad", [0, 0, np.pi / 2], RZ90),
        ("fanuc-wpr", [90, 0, 0], RX90),  # W about the fixed X axis
        ("fanuc-wpr", [0, 0, 90], RZ90),
        ("rotvec", [0, 0, np.pi / 2], RZ90),  # Universal Robots
        ("quat-xyzw", [0, 0, np.sqrt(0.5), np.sqrt(0.5)], RZ90),  # ROS
        ("quat-wxyz", [np.sqrt(0.5), 0, 0, np.sqrt(0.5)], RZ90),  # ABB q1..q4
    ],
)
def test_each_convention_gives_the_known_matrix(convention, values, matrix):
    np.testing.assert_allclose(to_matrices([values], convention)[0], matrix, atol=1e-12)


def test_kuka_abc_is_roll_pitch_yaw_read_backwards():
    a, b, c = 30.0, -20.0, 75.0
    np.testing.assert_allclose(to_matrices([[a, b, c]], "kuka-abc"), to_matrices([[c, b, a]], "rpy-deg"), atol=1e-12)


@pytest.mark.parametrize("convention", sorted(CONVENTIONS))
def test_every_convention_round_trips(convention):
    rotations = Rotation.random(5, random_state=7).as_matrix()
    np.testing.assert_allclose(to_matrices(from_matrices(rotations, convention), convention), rotations, atol=1e-9)


def test_a_quaternion_in_the_other_order_or_not_unit_is_refused():
    with pytest.raises(ValueError, match="norm 1.414214, not 1"):
        to_matrices([[1, 0, 0, 1]], "quat-wxyz")
    with pytest.raises(ValueError, match="needs 4 numbers"):
        to_matrices([[1, 0, 0]], "quat-xyzw")
    with pytest.raises(ValueError, match="unknown rotation convention 'abc'"):
        to_matrices([[0, 0, 0]], "abc")
