"""The pose of one frame in another at a given time, from the links of a ROS tf tree.

A link is one parent -> child edge as a ``geometry_msgs/TransformStamped`` carries it: the pose of
``child_frame_id`` in ``header.frame_id`` (``child_in_parent``). Every frame has at most one parent,
so two frames meet at their nearest common ancestor and ``effector_in_base`` is
``inverse(base_in_ancestor) @ effector_in_ancestor``, each the product of the links down to it.

Static links (``/tf_static``) hold at every time. A dynamic link (``/tf``) at a stamp t is, as in
tf2's ``lookupTransform``, interpolated between its messages just before and just after t (linear
in translation, slerp in rotation) when both lie within the tolerance of t; otherwise it is its
nearest message if that lies within the tolerance; otherwise there is none, and the lookup names
the link and how far its nearest message is.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation


class TfGap(LookupError):
    """No value of a link within the tolerance of a stamp, or no path between two frames."""


@dataclass
class Link:
    """One parent -> child edge: its messages sorted by stamp (one for a static link)."""

    parent: str
    child: str
    static: bool
    stamps_ns: list[int] = field(default_factory=list)
    xyz_m: list = field(default_factory=list)
    quat_xyzw: list = field(default_factory=list)

    def matrix(self, i: int) -> np.ndarray:
        m = np.eye(4)
        m[:3, :3] = Rotation.from_quat(self.quat_xyzw[i]).as_matrix()
        m[:3, 3] = self.xyz_m[i]
        return m

    def sort(self) -> None:
        order = np.argsort(self.stamps_ns, kind="stable")
        self.stamps_ns = np.asarray(self.stamps_ns, dtype=np.int64)[order]
        self.xyz_m = np.asarray(self.xyz_m, float)[order]
        self.quat_xyzw = np.asarray(self.quat_xyzw, float)[order]

    def at(self, stamp_ns: int, tolerance_ns: int) -> tuple[np.ndarray, str]:
        """``(child_in_parent 4x4, "static" | "interpolated" | "nearest")`` at ``stamp_ns``, else `TfGap`."""
        if self.static:
            return self.matrix(-1), "static"
        after = int(np.searchsorted(self.stamps_ns, stamp_ns, side="left"))
        before = after - 1 if after == len(self.stamps_ns) or self.stamps_ns[after] != stamp_ns else after
        gaps = {i: abs(int(self.stamps_ns[i]) - stamp_ns) for i in (before, after) if 0 <= i < len(self.stamps_ns)}
        near = {i: gap for i, gap in gaps.items() if gap <= tolerance_ns}
        if len(near) == 2 and before != after:
            return self._interpolated(before, after, stamp_ns), "interpolated"
        if near:
            return self.matrix(min(near, key=near.get)), "nearest"
        nearest = f"nearest message {min(gaps.values()) / 1e9:.6g} s away" if gaps else "no message"
        raise TfGap(f"no tf {self.parent} -> {self.child} within {tolerance_ns / 1e9:g} s ({nearest})")

    def _interpolated(self, i: int, j: int, stamp_ns: int) -> np.ndarray:
        s = (stamp_ns - int(self.stamps_ns[i])) / (int(self.stamps_ns[j]) - int(self.stamps_ns[i]))
        r0, r1 = Rotation.from_quat(self.quat_xyzw[i]), Rotation.from_quat(self.quat_xyzw[j])
        m = np.eye(4)
        m[:3, :3] = (r0 * Rotation.from_rotvec(s * (r0.inv() * r1).as_rotvec())).as_matrix()
        m[:3, 3] = (1 - s) * self.xyz_m[i] + s * self.xyz_m[j]
        return m


def frame_name(name: str) -> str:
    """tf2 frame ids have no leading slash; ROS 1 and early ROS 2 bags often wrote one."""
    return name.lstrip("/")


class TfTree:
    """The links of a recording, keyed by child frame."""

    def __init__(self) -> None:
        self.links: dict[str, Link] = {}

    def add(self, parent: str, child: str, stamp_ns: int, xyz_m, quat_xyzw, static: bool) -> None:
        """One TransformStamped; a frame given a second, different parent is refused (`ValueError`)."""
        parent, child = frame_name(parent), frame_name(child)
        link = self.links.setdefault(child, Link(parent, child, static))
        if link.parent != parent:
            raise ValueError(f"frame {child!r} has two parents, {link.parent!r} and {parent!r}: not a tf tree")
        link.static = link.static and static
        link.stamps_ns.append(int(stamp_ns))
        link.xyz_m.append(np.asarray(xyz_m, float))
        link.quat_xyzw.append(np.asarray(quat_xyzw, float))

    def finish(self) -> None:
        """Sort every link's messages by stamp (call once, after the last `add`)."""
        for link in self.links.values():
            link.sort()

    @property
    def frames(self) -> list[str]:
        return sorted({f for link in self.links.values() for f in (link.parent, link.child)})

    def _up(self, frame: str) -> list[str]:
        """``frame`` and its ancestors, up to the root."""
        chain = [frame]
        while chain[-1] in self.links and len(chain) <= len(self.links):
            chain.append(self.links[chain[-1]].parent)
        return chain

    def chain(self, base: str, effector: str) -> tuple[list[Link], list[Link]]:
        """The links from the common ancestor down to ``base`` and down to ``effector``, else `TfGap`."""
        for name in (base, effector):
            if name not in self.frames:
                raise TfGap(f"frame {name!r} is not in the tf tree; its frames are {', '.join(self.frames)}")
        up_base, up_effector = self._up(base), self._up(effector)
        common = next((f for f in up_effector if f in up_base), None)
        if common is None:
            raise TfGap(
                f"{base!r} and {effector!r} are in separate tf trees (roots {up_base[-1]!r}, {up_effector[-1]!r})"
            )

        def down(chain: list[str]) -> list[Link]:
            return [self.links[f] for f in reversed(chain[: chain.index(common)])]

        return down(up_base), down(up_effector)

    def lookup(self, base: str, effector: str, stamp_ns: int, tolerance_ns: int) -> tuple[np.ndarray, list[str]]:
        """``(effector_in_base 4x4, how each dynamic link was found)`` at ``stamp_ns``, else `TfGap`."""
        to_base, to_effector = self.chain(base, effector)
        how, poses = [], []
        for links in (to_base, to_effector):
            pose = np.eye(4)
            for link in links:
                matrix, found = link.at(stamp_ns, tolerance_ns)
                pose = pose @ matrix
                how += [] if found == "static" else [found]
            poses.append(pose)
        return np.linalg.inv(poses[0]) @ poses[1], how
