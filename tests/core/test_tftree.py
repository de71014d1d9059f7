"""The tf tree of a bag: links chained through the common ancestor, static links always, dynamic
ones interpolated or nearest within the tolerance, a gap named with its link."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from spotcal.core.tftree import TfGap, TfTree

MS = 1_000_000


def matrix(rotvec, xyz):
    m = np.eye(4)
    m[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
    m[:3, 3] = xyz
    return m


def add(tree, parent, child, stamp_ns, m, static=False):
    tree.add(parent, child, stamp_ns, m[:3, 3], Rotation.from_matrix(m[:3, :3]).as_quat(), static)


@pytest.fixture
def tree():
    """world -> base (static), world -> a (dynamic) -> b (static) -> tool (dynamic)."""
    rng = np.random.default_rng(1)
    t = TfTree()
    links = {name: matrix(rng.normal(size=3), rng.normal(size=3)) for name in ("base", "a", "b", "tool")}
    add(t, "/world", "base", 0, links["base"], static=True)
    add(t, "b", "tool", 100 * MS, links["tool"])
    add(t, "world", "a", 100 * MS, links["a"])
    add(t, "a", "b", 0, links["b"], static=True)
    t.finish()
    return t, links


def test_effector_in_base_chains_up_to_the_common_frame_and_down(tree):
    tree, links = tree
    pose, how = tree.lookup("base", "tool", 103 * MS, 5 * MS)
    assert np.allclose(pose, np.linalg.inv(links["base"]) @ links["a"] @ links["b"] @ links["tool"])
    assert how == ["nearest", "nearest"]  # base and b are static: no lookup to report


def test_a_dynamic_link_between_two_messages_in_tolerance_is_interpolated_as_tf2_does():
    tree = TfTree()
    add(tree, "base", "tool", 0, matrix([0, 0, 0], [0, 0, 0]))
    add(tree, "base", "tool", 10 * MS, matrix([0, 0, np.radians(20)], [0.01, 0, 0]))
    tree.finish()
    pose, how = tree.lookup("base", "tool", 5 * MS, 5 * MS)
    assert how == ["interpolated"]
    assert np.allclose(pose, matrix([0, 0, np.radians(10)], [0.005, 0, 0]))
    pose, how = tree.lookup("base", "tool", 9 * MS, 5 * MS)  # the message before is 9 ms away
    assert how == ["nearest"] and np.allclose(pose, matrix([0, 0, np.radians(20)], [0.01, 0, 0]))


def test_no_message_within_the_tolerance_names_the_link_and_how_far_the_nearest_is(tree):
    tree, _ = tree
    with pytest.raises(TfGap, match=r"no tf world -> a within 0.005 s \(nearest message 0.006 s away\)"):
        tree.lookup("base", "tool", 106 * MS, 5 * MS)


def test_frames_that_are_not_one_tree_are_refused(tree):
    tree, _ = tree
    with pytest.raises(ValueError, match="two parents"):
        add(tree, "base", "b", 0, np.eye(4))
    with pytest.raises(TfGap, match="'flange' is not in the tf tree"):
        tree.chain("base", "flange")
    add(tree, "other_root", "camera", 0, np.eye(4), static=True)
    tree.finish()
    with pytest.raises(TfGap, match="separate tf trees"):
        tree.chain("base", "camera")
