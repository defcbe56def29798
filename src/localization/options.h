// The localizer options' rules that the per-sample path needs too (without an exception).
#pragma once

#include "proprio/core/types.h"

namespace proprio::localization {

/// The first joint whose noise breaks the rule of LocalizerOptions::noise.joint_nm — finite,
/// not negative, and above zero unless min_joint_noise_nm lifts it — or −1 when none does.
/// @param noise the noise per joint, N·m
/// @param min_joint_noise_nm the floor it is lifted to (0: none)
/// @return the joint's index (0-based), or −1
int badJointNoise(const JointVector& noise, double min_joint_noise_nm);

}  // namespace proprio::localization
