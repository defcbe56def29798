#include "proprio/core/live_input.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "proprio/core/error.h"

namespace proprio {

namespace {

/// The number a name ends with ("iiwa_joint_3" → 3), or -1.
int trailingNumber(const std::string& name) {
  size_t i = name.size();
  while (i > 0 && std::isdigit(static_cast<unsigned char>(name[i - 1]))) --i;
  if (i == name.size() || name.size() - i > 6) return -1;
  return std::stoi(name.substr(i));
}

bool allFinite(ArrayRef<double> v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

bool sameNames(ArrayRef<std::string> a, const std::vector<std::string>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin());
}

}  // namespace

JointMapping JointMapping::identity(int dof) {
  JointMapping m;
  m.index_.resize(static_cast<size_t>(dof));
  for (int j = 0; j < dof; ++j) m.index_[static_cast<size_t>(j)] = j;
  return m;
}

JointMapping JointMapping::build(const std::vector<std::string>& model_names,
                                 ArrayRef<std::string> message_names,
                                 const std::vector<std::string>& configured_names) {
  const auto find = [&](const std::string& name) {
    const auto it = std::find(message_names.begin(), message_names.end(), name);
    return it == message_names.end() ? -1 : static_cast<int>(it - message_names.begin());
  };
  const bool exact = std::all_of(model_names.begin(), model_names.end(),
                                 [&](const std::string& n) { return find(n) >= 0; });
  JointMapping m;
  m.index_.resize(model_names.size());
  for (size_t j = 0; j < model_names.size(); ++j) {
    int k = -1;
    if (!configured_names.empty()) {
      k = find(configured_names[j]);
    } else if (exact) {
      k = find(model_names[j]);
    } else {
      // By trailing number; it must be unique among the message's names.
      for (size_t i = 0; i < message_names.size(); ++i) {
        if (trailingNumber(message_names[i]) != static_cast<int>(j) + 1) continue;
        if (k >= 0) {
          throw Error("joint names: both '" + message_names[static_cast<size_t>(k)] + "' and '" +
                      message_names[i] + "' end in " + std::to_string(j + 1) +
                      "; set the joint names explicitly");
        }
        k = static_cast<int>(i);
      }
    }
    if (k < 0) {
      std::string have;
      for (const std::string& n : message_names) have += (have.empty() ? "" : ", ") + n;
      const std::string wanted = configured_names.empty() ? model_names[j] : configured_names[j];
      throw Error("joint names: no message joint for model joint " + std::to_string(j + 1) + " ('" +
                  wanted + "'); the message has [" + have + "]");
    }
    m.index_[j] = k;
  }
  return m;
}

bool JointMapping::isIdentity() const {
  for (size_t j = 0; j < index_.size(); ++j)
    if (index_[j] != static_cast<int>(j)) return false;
  return true;
}

int JointMapping::minimumSize() const {
  return index_.empty() ? 0 : *std::max_element(index_.begin(), index_.end()) + 1;
}

const char* toString(InputIssue issue) {
  switch (issue) {
    case InputIssue::kJointOrder:
      return "joint_order";
    case InputIssue::kUnmappedJoints:
      return "unmapped_joints";
    case InputIssue::kWrongSize:
      return "wrong_size";
    case InputIssue::kMissingVelocity:
      return "missing_velocity";
    case InputIssue::kNonFinite:
      return "non_finite";
    case InputIssue::kDuplicateTime:
      return "duplicate_time";
    case InputIssue::kLate:
      return "a message older than the one before it (late, overtaken): dropped";
    case InputIssue::kTimeBackwards:
      return "time_backwards";
    case InputIssue::kGap:
      return "gap";
    case InputIssue::kExternalTorqueStale:
      return "external_torque_stale";
    case InputIssue::kExternalTorqueBad:
      return "external_torque_bad";
  }
  return "unknown";
}

const char* describe(InputIssue issue) {
  switch (issue) {
    case InputIssue::kJointOrder:
      return "joint names are not in the model's order (or include other joints): remapped by name";
    case InputIssue::kUnmappedJoints:
      return "a model joint is missing from the message's names: such messages are dropped";
    case InputIssue::kWrongSize:
      return "position or effort has fewer entries than the names or the model: dropped";
    case InputIssue::kMissingVelocity:
      return "no joint velocity in the message: derived from successive positions";
    case InputIssue::kNonFinite:
      return "NaN or Inf in a message: dropped";
    case InputIssue::kDuplicateTime:
      return "a message with the previous one's time stamp: dropped";
    case InputIssue::kLate:
      return "a message older than the one before it (late, overtaken): dropped";
    case InputIssue::kTimeBackwards:
      return "time went backwards (a bag loop or a clock reset): estimator and detector restarted";
    case InputIssue::kGap:
      return "a gap in the stream (dropped messages or a restarted publisher): estimator and "
             "detector restarted";
    case InputIssue::kExternalTorqueStale:
      return "the external-torque stream is stale or absent: samples go on without it";
    case InputIssue::kExternalTorqueBad:
      return "an external-torque message cannot be mapped to the model's joints or holds NaN: "
             "ignored";
  }
  return "unknown";
}

LiveInput::LiveInput(const RobotModel& model, LiveInputOptions options)
    : model_(model), options_(std::move(options)), sample_(Sample::zeros(model.dof())) {
  if (!options_.joint_names.empty() &&
      static_cast<int>(options_.joint_names.size()) != model.dof()) {
    throw Error("joint names: " + std::to_string(options_.joint_names.size()) + " given, robot '" +
                model.name() + "' has " + std::to_string(model.dof()) + " joints");
  }
  ext_.setZero(model.dof());
}

LiveVerdict LiveInput::report(LiveVerdict v, InputIssue issue) {
  auto& c = counts_[static_cast<size_t>(issue)];
  v.has_issue = true;
  v.issue = issue;
  v.first = c == 0;
  ++c;
  return v;
}

bool LiveInput::remap(ArrayRef<std::string> names, JointMapping& mapping,
                      std::vector<std::string>& cached, bool& ok) {
  if (!cached.empty() && sameNames(names, cached)) return ok;
  cached.assign(names.begin(), names.end());
  try {
    mapping = names.empty() ? JointMapping::identity(model_.dof())
                            : JointMapping::build(model_.jointNames(), names, options_.joint_names);
    ok = true;
  } catch (const Error&) {
    ok = false;
  }
  return ok;
}

LiveVerdict LiveInput::jointState(double t, ArrayRef<std::string> names, ArrayRef<double> position,
                                  ArrayRef<double> velocity, ArrayRef<double> effort) {
  LiveVerdict v;
  const int n = model_.dof();
  if (names.empty() && (static_cast<int>(position.size()) != n))
    return report(v, InputIssue::kWrongSize);
  if (!remap(names, mapping_, names_, mapping_ok_)) return report(v, InputIssue::kUnmappedJoints);
  const size_t need = static_cast<size_t>(
      std::max<int>(mapping_.minimumSize(), names.empty() ? n : static_cast<int>(names.size())));
  if (position.size() < need || effort.size() < need) return report(v, InputIssue::kWrongSize);
  if (!std::isfinite(t) || !allFinite(position) || !allFinite(effort) || !allFinite(velocity))
    return report(v, InputIssue::kNonFinite);

  // Time: repeated stamps are dropped, going back or a long gap restarts the estimator.
  if (have_prev_ && t == prev_t_) return report(v, InputIssue::kDuplicateTime);
  if (have_prev_ && t < prev_t_ && prev_t_ - t <= options_.gap_reset_s)
    return report(v, InputIssue::kLate);
  v.accept = true;
  if (have_prev_ && t < prev_t_) {
    v.reset = true;
    v = report(v, InputIssue::kTimeBackwards);
  } else if (have_prev_ && t - prev_t_ > options_.gap_reset_s) {
    v.reset = true;
    v = report(v, InputIssue::kGap);
  }
  prev_t_ = t;
  have_prev_ = true;

  sample_.t = t;
  sample_.has_dq = velocity.size() >= need;
  for (int j = 0; j < n; ++j) {
    const size_t k = static_cast<size_t>(mapping_.messageIndex(j));
    sample_.q[j] = position[k];
    sample_.tau[j] = effort[k];
    sample_.dq[j] = sample_.has_dq ? velocity[k] : 0.0;
  }
  sample_.has_tau_ext_robot = have_ext_ && std::abs(t - ext_t_) <= options_.external_max_age_s;
  if (sample_.has_tau_ext_robot) sample_.tau_ext_robot = ext_;
  ++accepted_;

  // Issues that do not stop the sample, reported after the ones above took precedence.
  if (!v.has_issue && !sample_.has_dq) v = report(v, InputIssue::kMissingVelocity);
  if (!v.has_issue && !names.empty() && !mapping_.isIdentity())
    v = report(v, InputIssue::kJointOrder);
  if (!v.has_issue && !names.empty() && static_cast<int>(names.size()) != n)
    v = report(v, InputIssue::kJointOrder);
  if (!v.has_issue && options_.expect_external_torque && !sample_.has_tau_ext_robot)
    v = report(v, InputIssue::kExternalTorqueStale);
  return v;
}

LiveVerdict LiveInput::externalTorque(double t, ArrayRef<std::string> names,
                                      ArrayRef<double> effort) {
  LiveVerdict v;
  const int n = model_.dof();
  if (!remap(names, ext_mapping_, ext_names_, ext_mapping_ok_))
    return report(v, InputIssue::kExternalTorqueBad);
  const size_t need = static_cast<size_t>(names.empty() ? n : ext_mapping_.minimumSize());
  if (effort.size() < need || !allFinite(effort) || !std::isfinite(t))
    return report(v, InputIssue::kExternalTorqueBad);
  for (int j = 0; j < n; ++j) ext_[j] = effort[static_cast<size_t>(ext_mapping_.messageIndex(j))];
  ext_t_ = t;
  have_ext_ = true;
  v.accept = true;
  return v;
}

}  // namespace proprio
