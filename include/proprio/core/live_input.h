// Live input: what a middleware adapter (the ROS node, a ROS 2 node later, a user's own bridge)
// gets from the robot — named joint arrays with a time stamp — turned into Samples for the
// CollisionMonitor, with what real systems do to a stream handled in one place: joints in
// another order or with extra joints (a gripper), missing velocities, repeated or backward time
// (a bag played in a loop), gaps (dropped messages, a restarted publisher), an external-torque
// stream that stops. Free of any middleware; the adapter only copies its message fields in.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "proprio/core/robot_model.h"
#include "proprio/core/sample.h"

namespace proprio {

/// A read-only view of a message's array (a std::vector, or a pointer and a size). Public
/// headers stay C++17 (ROS 1 message headers do not compile as C++20), so no std::span.
template <typename T>
class ArrayRef {
 public:
  ArrayRef() = default;
  ArrayRef(const T* data, size_t size) : data_(data), size_(size) {}
  template <typename Alloc>
  ArrayRef(const std::vector<T, Alloc>& v)  // NOLINT: implicit, as std::span
      : data_(v.data()), size_(v.size()) {}
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const T& operator[](size_t i) const { return data_[i]; }

 private:
  const T* data_ = nullptr;
  size_t size_ = 0;
};

/// Message index of each model joint. Names match the model's exactly, else the given list
/// (the message name of each model joint, in model order), else by their trailing number
/// ("iiwa_joint_3", "panda_joint3" and "joint3" are all joint 3). Extra names are ignored.
class JointMapping {
 public:
  /// The mapping of one message's names.
  /// @param model_names the model's joint names, in model order
  /// @param message_names the message's names (empty: identity)
  /// @param configured_names the message name of each model joint, in model order; empty: the
  ///   rules above
  /// @return the mapping
  /// @throws proprio::Error naming the model joint that no message name matches
  static JointMapping build(const std::vector<std::string>& model_names,
                            ArrayRef<std::string> message_names,
                            const std::vector<std::string>& configured_names = {});
  /// The identity mapping for messages without names (then they must be in model order).
  /// @param dof the number of joints
  /// @return the mapping
  static JointMapping identity(int dof);
  /// @param joint the model joint, 0..dof−1
  /// @return the index of its entry in the message
  int messageIndex(int joint) const { return index_[static_cast<size_t>(joint)]; }
  /// @return the number of model joints mapped
  int dof() const { return static_cast<int>(index_.size()); }
  /// @return whether every model joint j is message entry j
  bool isIdentity() const;
  /// @return how many entries a message needs at least
  int minimumSize() const;

 private:
  std::vector<int> index_;
};

/// What happened to a stream, each reported once by the adapter (first()) and counted.
enum class InputIssue : std::uint8_t {
  kJointOrder,       ///< names in another order than the model's, or extra joints: remapped
  kUnmappedJoints,   ///< a model joint is not in the message: sample dropped
  kWrongSize,        ///< position or effort shorter than the names or the model: dropped
  kMissingVelocity,  ///< no velocity in the message: derived from positions
  kNonFinite,        ///< NaN or Inf in a field: dropped
  kDuplicateTime,    ///< same stamp as the previous sample: dropped
  kLate,             ///< before the previous stamp by at most gap_reset_s (overtaken): dropped
  kTimeBackwards,    ///< before the previous stamp by more (a bag loop, a clock reset): restarted
  kGap,              ///< longer than LiveInputOptions::gap_reset_s since the last sample:
                     ///< restarted (dropped messages, a restarted publisher)
  kExternalTorqueStale,  ///< the external-torque stream is older than external_max_age_s
  kExternalTorqueBad,    ///< an external-torque message that cannot be mapped or is not finite
};
inline constexpr int kInputIssueCount = 11;
/// @param issue an input issue
/// @return one line describing it and what is done about it
const char* describe(InputIssue issue);
/// @param issue an input issue
/// @return its short name, as the ROS node's diagnostics write it
const char* toString(InputIssue issue);

struct LiveInputOptions {
  /// Message name of each model joint, in model order; empty: automatic (see JointMapping).
  std::vector<std::string> joint_names;
  /// A gap longer than this, or time going back by more than this, restarts the estimator and
  /// detector; a message older than the previous one by less is late and dropped, s.
  double gap_reset_s = 0.2;
  /// The robot's external-torque estimate is used only while younger than this, s.
  double external_max_age_s = 0.05;
  /// Whether an external-torque stream is expected (then its absence is an issue).
  bool expect_external_torque = false;
};

struct LiveVerdict {
  bool accept = false;  ///< sample() holds a sample for CollisionMonitor::update
  bool reset = false;   ///< call CollisionMonitor::reset() before that update
  bool has_issue = false;
  InputIssue issue = InputIssue::kJointOrder;
  bool first = false;  ///< the first time this issue happened: log it now (and only now)
};

class LiveInput {
 public:
  /// @param model the robot (its joint names and dof)
  /// @param options joint names, gap and age limits
  /// @throws proprio::Error if joint_names is given with the wrong count
  LiveInput(const RobotModel& model, LiveInputOptions options = {});

  /// A joint-state message. The mapping is rebuilt only when names change; allocation-free
  /// otherwise.
  /// @param t its time stamp, s
  /// @param names its joint names (may be empty: model order)
  /// @param position joint positions, rad
  /// @param velocity joint velocities, rad/s (may be empty: derived from q)
  /// @param effort the measured joint torques, N·m
  /// @return whether sample() now holds a sample for the monitor, whether to reset it first, and
  ///   the issue found (if any)
  LiveVerdict jointState(double t, ArrayRef<std::string> names, ArrayRef<double> position,
                         ArrayRef<double> velocity, ArrayRef<double> effort);
  /// The robot's own external-torque estimate (effort of a joint-state message), held and
  /// attached to the following joint states while younger than external_max_age_s.
  /// @param t its time stamp, s
  /// @param names its joint names (may be empty: model order)
  /// @param effort the estimate, N·m
  /// @return accept when the estimate was taken (it then rides on the next joint states, not a
  ///   sample by itself); else the issue found
  LiveVerdict externalTorque(double t, ArrayRef<std::string> names, ArrayRef<double> effort);

  /// @return the sample the last accepting verdict was about
  const Sample& sample() const { return sample_; }
  /// @param issue an input issue
  /// @return how many times it happened so far
  std::uint64_t count(InputIssue issue) const { return counts_[static_cast<size_t>(issue)]; }
  /// @return how many samples were accepted so far
  std::uint64_t accepted() const { return accepted_; }

 private:
  LiveVerdict report(LiveVerdict v, InputIssue issue);
  /// Rebuilds `mapping` when `names` differ from `cached`; false if a model joint is missing.
  bool remap(ArrayRef<std::string> names, JointMapping& mapping, std::vector<std::string>& cached,
             bool& ok);

  RobotModel model_;  // a shared handle: the caller's model may be a temporary
  LiveInputOptions options_;
  Sample sample_;
  JointMapping mapping_, ext_mapping_;
  std::vector<std::string> names_, ext_names_;
  bool mapping_ok_ = false, ext_mapping_ok_ = false;
  bool have_prev_ = false;
  double prev_t_ = 0.0;
  JointVector ext_;
  bool have_ext_ = false;
  double ext_t_ = 0.0;
  std::array<std::uint64_t, kInputIssueCount> counts_{};
  std::uint64_t accepted_ = 0;
};

}  // namespace proprio
