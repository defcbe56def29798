#include "proprio/core/validate.h"

#include "core/io/recording_detail.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>

#include "proprio/core/dynamics.h"
#include "proprio/core/error.h"
#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"
#include "proprio/core/sample.h"
#include "proprio/core/skeleton.h"

namespace proprio {
namespace fs = std::filesystem;

namespace {
constexpr double kSTolerance = 0.01;  // s from the point vs the label

std::string shortNumber(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// Finite values no robot measures (the monitor rejects such samples as kImplausible).
template <typename Add>
void checkPlausible(const Recording& rec, const SampleLimits& limits, Add add) {
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    const Sample& s = rec.samples[i];
    if (checkSample(s, limits) != Status::kImplausible) continue;
    auto over = [&](const char* name, const JointVector& v, const JointVector& lim, bool present) {
      for (int j = 0; present && j < v.size(); ++j)
        if (std::abs(v[j]) > lim[j]) {
          add(i, std::string(name) + std::to_string(j + 1) + " = " + shortNumber(v[j]) +
                     " is beyond anything the robot measures (|value| <= " + shortNumber(lim[j]) +
                     "); the monitor rejects this sample");
          return;
        }
    };
    if (std::abs(s.t) > limits.t) add(i, "t = " + shortNumber(s.t) + " beyond 1e9 s");
    over("q", s.q, limits.q, true);
    over("dq", s.dq, limits.dq, s.has_dq);
    over("tau", s.tau, limits.tau, true);
    over("tau_ext_robot", s.tau_ext_robot, limits.tau, s.has_tau_ext_robot);
  }
}
// The ground truth sample by sample (validateRecording's checks; the skeleton's only with a
// model): add(i, what) for each violation at sample i.
template <typename Add>
void checkTruth(const Recording& rec, const std::string& dir, const RobotModel* model, Add add,
                int* event_count) {
  (void)dir;
  if (!rec.meta.labelled) return;

  std::unique_ptr<Dynamics> dyn;
  std::unique_ptr<Skeleton> skel;
  if (model) {  // the skeleton check (validate only: it costs a forward kinematics a sample)
    dyn = std::make_unique<Dynamics>(*model);
    skel = std::make_unique<Skeleton>(*model);
  }
  struct EventInfo {
    size_t first, last;
    std::string hardness, motion, intent;
  };
  std::map<int, EventInfo> events;
  int previous_event = 0;
  for (size_t i = 0; i < rec.truth.size(); ++i) {
    const TruthSample& t = rec.truth[i];
    if (t.contact) {
      if (t.link < 1) add(i, "contact = 1 but link = " + std::to_string(t.link));
      if (t.event < 1) add(i, "contact = 1 but event = " + std::to_string(t.event));
      if (t.n_contacts < 1) add(i, "contact = 1 but n_contacts = " + std::to_string(t.n_contacts));
    } else {
      if (t.link != 0) add(i, "contact = 0 but link = " + std::to_string(t.link));
      if (t.event != 0) add(i, "contact = 0 but event = " + std::to_string(t.event));
      if (t.n_contacts != 0) add(i, "contact = 0 but n_contacts = " + std::to_string(t.n_contacts));
      if (t.has_point || t.has_force || t.has_s) add(i, "point, force or s given without contact");
      if (!t.hardness.empty() || !t.motion.empty() || !t.intent.empty())
        add(i, "hardness, motion or intent given without contact");
    }
    // Several contacts (DATASET.md §4): counted by n_contacts, only with contact, each a force
    // no larger than the one in the main columns, and distinct ids where ids are given.
    if (!t.further.empty()) {
      if (!t.contact) add(i, "a further contact (link_2 …) given without contact");
      if (t.n_contacts < 1 + static_cast<int>(t.further.size()))
        add(i, "n_contacts = " + std::to_string(t.n_contacts) + " but " +
                   std::to_string(1 + t.further.size()) + " contacts are given");
      double previous = t.has_force ? t.force.norm() : std::numeric_limits<double>::infinity();
      for (size_t k = 0; k < t.further.size(); ++k) {
        const ContactLabel& c = t.further[k];
        const double f = c.force.norm();
        if (!c.point.allFinite() || !c.force.allFinite())
          add(i, "contact " + std::to_string(k + 2) + "'s point or force is not finite");
        else if (f > previous * (1.0 + 1e-9) + 1e-9)
          add(i, "contact " + std::to_string(k + 2) + "'s force " + std::to_string(f) +
                     " N exceeds the one before it (" + std::to_string(previous) +
                     " N): contacts are numbered by decreasing force");
        previous = f;
        if (c.id > 0 && c.id == t.contact_id)
          add(i, "contact " + std::to_string(k + 2) + " has the id of the first (" +
                     std::to_string(c.id) + ")");
        for (size_t m = 0; m < k; ++m)
          if (c.id > 0 && c.id == t.further[m].id)
            add(i, "contacts " + std::to_string(m + 2) + " and " + std::to_string(k + 2) +
                       " have the same id " + std::to_string(c.id));
      }
    }
    if (t.has_s && (t.s < 0.0 || t.s > 1.0))
      add(i, "s = " + std::to_string(t.s) + " outside [0, 1]");
    if (t.contact && t.has_point && t.has_s && dyn && skel && t.link >= 1 &&
        t.link <= model->dof()) {
      dyn->updateKinematics(rec.samples[i].q);
      const double s_point = skel->sOfPoint(*dyn, t.link, t.point);
      if (std::abs(s_point - t.s) > kSTolerance)
        add(i, "s = " + std::to_string(t.s) + " but the point projects to s = " +
                   std::to_string(s_point) + " on link " + std::to_string(t.link) + "'s segment");
    }
    if (t.event > 0) {
      auto [it, inserted] =
          events.try_emplace(t.event, EventInfo{i, i, t.hardness, t.motion, t.intent});
      EventInfo& e = it->second;
      if (!inserted) {
        if (previous_event != t.event)
          add(i, "event " + std::to_string(t.event) +
                     " resumes after other samples (ids must be unique per event)");
        e.last = i;
        if (t.hardness != e.hardness || t.motion != e.motion || t.intent != e.intent)
          add(i, "event " + std::to_string(t.event) + " changes its labels");
      }
    }
    previous_event = t.event;
  }
  // An event of one sample is allowed: a strike that bounces off between two output instants
  // (docs/design/simulator.md) is seen at one sample.
  if (event_count) *event_count = static_cast<int>(events.size());
}

}  // namespace

ValidationReport validateRecording(const std::string& dir, size_t max_violations) {
  ValidationReport rep;
  Recording rec;
  try {
    rec = detail::loadRecordingFiles(dir, {});
  } catch (const Error& e) {
    rep.violations.push_back(e.what());
    return rep;
  }
  rep.samples = static_cast<long>(rec.samples.size());
  const std::string csv = (fs::path(dir) / "samples.csv").string();
  auto add = [&](size_t i, const std::string& what) {
    if (rep.violations.size() >= max_violations) {
      rep.truncated = true;
      return;
    }
    rep.violations.push_back(csv + ":" + std::to_string(i + 2) + ": " + what);
  };

  // The robot, for the skeleton check (a recording may name a robot this machine lacks).
  std::optional<RobotModel> model;
  try {
    model = RobotModel::load(Recording::resolveRobot(dir, rec.meta.robot));
    if (model->dof() != rec.meta.joints) {
      rep.violations.push_back((fs::path(dir) / "meta.json").string() +
                               ": joints = " + std::to_string(rec.meta.joints) + " but robot '" +
                               rec.meta.robot + "' has " + std::to_string(model->dof()));
      model.reset();
    }
  } catch (const Error& e) {
    rep.violations.push_back((fs::path(dir) / "meta.json").string() + ": robot: " + e.what());
  }
  if (model) checkPlausible(rec, SampleLimits::of(*model), add);
  checkTruth(rec, dir, model ? &*model : nullptr, add, &rep.events);
  return rep;
}

void requireConsistent(const Recording& rec, const std::string& dir) {
  std::string first;
  int more = 0;
  auto add = [&](size_t i, const std::string& what) {
    if (first.empty())
      first = (fs::path(dir) / "samples.csv").string() + ":" + std::to_string(i + 2) + ": " + what;
    else
      ++more;
  };
  checkTruth(rec, dir, nullptr, add, nullptr);
  if (!first.empty())
    throw Error(first + (more ? " (and " + std::to_string(more) + " more" : " (") +
                "; proprio validate " + dir + " lists them)");
}

}  // namespace proprio
