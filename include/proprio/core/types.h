// Fixed-capacity Eigen types for per-sample state: sized at run time (6, 7, ... joints), stored
// inline (no heap), so the per-sample path never allocates.
#pragma once

#include <Eigen/Core>

/// proprio: collision information from the joint torque sensors of a robot arm
/// (docs/guide/library.md).
namespace proprio {

/// Largest number of joints a model may have.
inline constexpr int kMaxDof = 12;

/// Joint-space vector (rad, rad/s, N·m, ...), size = model dof, capacity kMaxDof.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxDof, 1>;
/// Joint-space matrix, e.g. the mass matrix M(q) (kg·m²).
using JointMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxDof, kMaxDof>;
/// Translational Jacobian of a point: 3 × dof (m/rad).
using PointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxDof>;

}  // namespace proprio
