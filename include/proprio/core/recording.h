// Recordings in the format of ../shared/DATASET.md: a directory with meta.json and samples.csv.
#pragma once

#include <algorithm>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "proprio/core/sample.h"

namespace proprio {

struct RecordingMeta {
  std::string format = "proprio-recording";
  int version = 1;
  std::string robot = "iiwa14";  ///< built-in name or a path relative to the recording
  int joints = 7;
  double rate_hz = 100.0;
  std::string source = "simulation";  ///< "simulation" or "robot"
  std::string scenario;
  std::optional<long long> seed;
  bool labelled = false;
  std::string notes;  ///< optional free text (an extension: DATASET.md allows added keys)
  /// `proprio simulate --randomize`: what was drawn for this recording, by option name (an
  /// extension, meta.json's "randomization" object); empty otherwise.
  std::vector<std::pair<std::string, double>> randomization;

  /// @return meta.json's text for these fields
  std::string toJson() const;
  /// Parses and checks meta.json's text.
  /// @param text the JSON text
  /// @param where what errors name (a file, a bag topic)
  /// @return the metadata
  /// @throws proprio::Error naming `where`, the key and the value of the first problem
  static RecordingMeta fromJson(const std::string& text, const std::string& where);
};

/// Ground truth of one sample (filled when meta.labelled).
/// A further simultaneous contact at a sample (../shared/DATASET.md §4, "Several contacts"): the
/// columns link_K, px_K … fz_K and contact_id_K, numbered from 2 by decreasing force.
struct ContactLabel {
  int link = 0;                                     ///< 1..n
  int id = 0;                                       ///< its id within the episode, 0: not given
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< base frame, m
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< on the robot, base frame, N
};

struct TruthSample {
  bool contact = false;
  int n_contacts = 0;
  int link = 0;
  bool has_point = false, has_force = false, has_s = false;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< base frame, m
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< on the robot, base frame, N
  double s = 0.0;
  std::string hardness, motion, intent;  ///< "" when empty
  int event = 0;
  /// The id within the episode of the contact in the columns above (contact_id; 0: not given).
  int contact_id = 0;
  /// The further contacts of this sample, by decreasing force (empty: one contact or none).
  std::vector<ContactLabel> further;
};

/// The index of the first sample at or after a time.
/// @param samples samples in time order
/// @param t the time, s
/// @return that index; samples.size() when every sample is before t
inline size_t sampleIndexAt(const std::vector<Sample>& samples, double t) {
  return static_cast<size_t>(std::lower_bound(samples.begin(), samples.end(), t,
                                              [](const Sample& s, double v) { return s.t < v; }) -
                             samples.begin());
}

/// A recording in memory: meta.json and samples.csv (../shared/DATASET.md, docs/guide/formats.md).
struct Recording {
  RecordingMeta meta;
  std::vector<Sample> samples;
  std::vector<long long> traj;     ///< per sample
  std::vector<TruthSample> truth;  ///< per sample when meta.labelled, else empty
  bool has_q_cmd = false;
  std::vector<JointVector> q_cmd;  ///< per sample when has_q_cmd

  /// Loads and validates dir/meta.json and dir/samples.csv.
  /// @param dir the recording's directory
  /// @param progress if given, called with the fraction read as the file is read (about every 1 %)
  /// @return the recording
  /// @throws proprio::Error naming the file, line, column and value of the first problem
  static Recording load(const std::string& dir, const std::function<void(double)>& progress = {});
  /// Writes dir/meta.json and dir/samples.csv through temporary files renamed at the end, so a
  /// failed write leaves no half-written recording. Creates dir if needed.
  /// @param dir the directory to write
  /// @throws proprio::Error naming the file when it cannot be written
  void save(const std::string& dir) const;
  /// The robot of meta.robot: a built-in name as is, a relative path resolved against dir.
  /// @param dir the recording's directory
  /// @param robot meta.json's robot
  /// @return a name or path for RobotModel::load
  static std::string resolveRobot(const std::string& dir, const std::string& robot);
  /// @return the time from the first sample to the last, s (0 without samples)
  double duration() const { return samples.empty() ? 0.0 : samples.back().t - samples.front().t; }
};

}  // namespace proprio
