"""Kinematics: link poses, joint frames, Jacobians."""

from hydroarm.kinematics.fk import fk, joint_frames, link_poses

__all__ = ["fk", "joint_frames", "link_poses"]
