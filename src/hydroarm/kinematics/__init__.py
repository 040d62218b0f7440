"""Kinematics: link poses, joint frames, centres of mass, Jacobians (base frame)."""

from hydroarm.kinematics.fk import com_positions, fk, joint_frames, link_poses
from hydroarm.kinematics.jacobian import jacobian, jacobian_dot_qd

__all__ = ["com_positions", "fk", "jacobian", "jacobian_dot_qd", "joint_frames", "link_poses"]
