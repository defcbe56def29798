#include "proprio/validate.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

#include "proprio/dynamics.h"
#include "proprio/error.h"
#include "proprio/recording.h"
#include "proprio/skeleton.h"

namespace proprio {
namespace fs = std::filesystem;

namespace {
constexpr double kSTolerance = 0.01;  // s from the point vs the label
}

ValidationReport validateRecording(const std::string& dir, size_t max_violations) {
  ValidationReport rep;
  Recording rec;
  try {
    rec = Recording::load(dir);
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
  if (rec.meta.source != "simulation" && rec.meta.source != "robot")
    rep.violations.push_back((fs::path(dir) / "meta.json").string() +
                             ": source must be \"simulation\" or \"robot\", got \"" +
                             rec.meta.source + "\"");
  if (!rec.meta.labelled) return rep;

  std::unique_ptr<Dynamics> dyn;
  std::unique_ptr<Skeleton> skel;
  if (model) {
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
    if (t.has_s && (t.s < 0.0 || t.s > 1.0))
      add(i, "s = " + std::to_string(t.s) + " outside [0, 1]");
    if (t.contact && t.has_point && t.has_s && dyn && t.link >= 1 && t.link <= model->dof()) {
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
  for (const auto& [id, e] : events)
    if (!(rec.samples[e.last].t > rec.samples[e.first].t))
      add(e.first, "event " + std::to_string(id) + " has start = end (a single sample)");
  rep.events = static_cast<int>(events.size());
  return rep;
}

}  // namespace proprio
