// The learners' data: recordings estimated and featurised, split by trajectory, and the sets
// each task trains and is scored on (per-sample rows, hard/soft spectra, event features).
// Shared by training (trainer.cpp) and evaluation (set_evaluation.cpp); not installed.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "proprio/core/offline.h"
#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"
#include "proprio/train/learning.h"

namespace proprio::learn {

// Isolation figures are also given on the samples whose contact force reaches this, N.
inline constexpr double kStrongForceN = 10.0;

/// 0 train, 1 validation, 2 test: by trajectory of a recording, never by frame.
int splitOf(const std::string& recording, long long traj, const LearningOptions& o);

// One recording, estimated and featurised.
struct Prepared {
  Recording rec;
  OfflineResult det;  // the threshold method's run, with τ_ext kept
  cv::Mat X;          // one float row per sample
  cv::Mat Xi;         // isolation features: rows of the samples in contact (others zero)
  std::vector<int> split;
  std::vector<double>
      rise_s;  // per detected event, its rise (eventRises, the observer's lag removed)
};

Prepared prepare(const RobotModel& model, const std::string& dir, const LearningOptions& o);

std::vector<Prepared> prepareAll(const RobotModel& model, const std::vector<std::string>& dirs,
                                 const LearningOptions& o,
                                 const std::function<void(const std::string&)>& progress);

// Rows of one split that `keep` selects (evenly thinned to at most `limit`), with the label
// `label` gives, as a float column.
using Keep = std::function<bool(const Prepared&, std::size_t)>;

using Label = std::function<float(const Prepared&, std::size_t)>;

void gather(const std::vector<Prepared>& data, int split, std::size_t limit, const Keep& keep,
            const Label& label, cv::Mat& X, cv::Mat& y, cv::Mat Prepared::*features = &Prepared::X);

extern const Keep kAll;

extern const Keep kInContact;

extern const Keep kWithS;

extern const Label kContact;

extern const Label kLink;

extern const Label kS;

/// Index of the first sample at or after t.
size_t indexAt(const std::vector<Sample>& samples, double t);

// One split of every recording as one recording (its samples in order, recordings one after
// another, event ids kept distinct), with its feature rows and the threshold method's output:
// what the event figures are computed on.
struct SplitView {
  Recording rec;
  cv::Mat X, Xi;
  std::vector<char> threshold_frame;
  std::vector<int> threshold_link;
  // With `surface`: per sample in labelled contact, the localization issue's surface method
  // (the recording's quiet-sample noise, warm-started while a contact lasts); 0 elsewhere.
  std::vector<int> surface_link;
  std::vector<double> surface_s;  // its s (NaN: no estimate)
  double hours = 0.0;
};

SplitView splitView(const std::vector<Prepared>& data, int split,
                    const RobotModel* surface = nullptr);

/// Per-frame decisions into events, as the threshold detector makes them (a 1-channel detector
/// on the 0/1 stream: minimum duration, release hold); `state` gets the online event state.
std::vector<Event> frameEvents(const Recording& rec, const std::vector<char>& frame,
                               std::vector<char>& state);

// --- Hard vs soft (Fig. 8): 1 s of tau_ext of all joints, a kFftPoints-point FFT, kFftBins
// magnitudes each (features.h).
inline const std::vector<std::string> kPlacements = {"before", "after", "centred"};

struct HardnessSet {
  cv::Mat X;                      // one row per detected event with a labelled hardness
  std::vector<int> label, split;  // label: 1 hard, 0 soft
};

/// The window [t0, t0 + 1 s) of a placement: before detection, after onset, centred on detection.
double windowStart(const std::string& placement, const Event& e);

HardnessSet hardnessSet(const std::vector<Prepared>& data, const std::string& placement, int dof);

cv::Mat rowsOf(const HardnessSet& h, int split, std::vector<int>* labels);

// --- Event classes (Fig. 7's taxonomy): hardness, motion and intent of each detected event,
// from what the first T seconds after its start show, for several T (how early a decision is
// good). Random forests on a small summary of τ_ext and q̇ over [t_start, t_start + T].
inline const std::vector<double> kHorizons = {0.02, 0.05, 0.1, 0.2, 1.0};

// The binary classes of Fig. 7, then the link (multi-class: event-level isolation).
inline const std::vector<std::string> kEventClasses = {"hardness", "motion", "intent", "link"};

inline constexpr size_t kLinkClass = 3;

struct EventSet {
  cv::Mat X;  // one row per detected event that overlaps a labelled contact
  std::vector<std::array<int, 4>> label;  // per class: 1 hard/dynamic/intended, 0 the other,
                                          // -1 unknown; the link 1..n
  std::vector<int> split;
  std::vector<char> truth_continuous, detected_continuous;
  std::vector<int> surface_link;  // the surface localizer's link at the window's peak (0: none)
  std::vector<double> rise_s;     // the event's rise (eventRises; NaN: not measured), s
};

EventSet eventSet(const std::vector<Prepared>& data, double horizon, const RobotModel& model);

/// Rows of `split` whose label for class c is known.
cv::Mat eventRows(const EventSet& s, int split, int c, std::vector<int>* labels);

}  // namespace proprio::learn
