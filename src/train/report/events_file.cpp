#include "train/report/events_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "proprio/core/error.h"

namespace proprio::report {

namespace {

using nlohmann::json;

struct Line {
  const std::string& path;
  long number;
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(path + ":" + std::to_string(number) + ": " + what);
  }
  double numberOf(const json& j, const char* key, bool required) const {
    if (!j.contains(key) || j[key].is_null()) {
      if (required) fail(std::string("missing '") + key + "'");
      return std::numeric_limits<double>::quiet_NaN();
    }
    if (!j[key].is_number()) fail(std::string("'") + key + "' is not a number");
    const double v = j[key].get<double>();
    if (!std::isfinite(v)) fail(std::string("'") + key + "' is not finite");
    return v;
  }
  Eigen::Vector3d vec3(const json& j, const char* key) const {
    const json& v = j[key];
    if (!v.is_array() || v.size() != 3) fail(std::string("'") + key + "' is not 3 numbers");
    Eigen::Vector3d out;
    for (int a = 0; a < 3; ++a) {
      if (!v[static_cast<size_t>(a)].is_number())
        fail(std::string("'") + key + "' is not 3 numbers");
      out[a] = v[static_cast<size_t>(a)].get<double>();
    }
    return out;
  }
  std::string text(const json& j, const char* key) const {
    if (!j.contains(key) || j[key].is_null()) return "";
    if (!j[key].is_string()) fail(std::string("'") + key + "' is not a string");
    return j[key].get<std::string>();
  }
};

// The `contacts` array of several contacts (../shared/DATASET.md §4), into the estimate.
// `link_probabilities` (optional): one probability in [0, 1] per link.
void parseLinkProbabilities(const json& j, const Line& line, int dof, ContactEstimate& est) {
  if (!j.contains("link_probabilities") || j["link_probabilities"].is_null()) return;
  const json& p = j["link_probabilities"];
  if (!p.is_array() || p.size() != static_cast<size_t>(dof))
    line.fail("'link_probabilities' is not " + std::to_string(dof) + " numbers");
  for (int k = 0; k < dof && k < kMaxDof; ++k) {
    const json& v = p[static_cast<size_t>(k)];
    if (!v.is_number() || !(v.get<double>() >= 0.0 && v.get<double>() <= 1.0))
      line.fail("'link_probabilities' entry " + std::to_string(k + 1) + " " + v.dump() +
                " is not a probability");
    est.link_probability[static_cast<size_t>(k)] = v.get<double>();
  }
}

void parseContacts(const json& j, const Line& line, int dof, ContactEstimate& est) {
  if (!j.contains("contacts") || j["contacts"].is_null()) return;
  const json& contacts = j["contacts"];
  if (!contacts.is_array()) line.fail("'contacts' is not an array");
  if (contacts.size() > static_cast<size_t>(kMaxContacts))
    line.fail("'contacts' holds " + std::to_string(contacts.size()) + " contacts, at most " +
              std::to_string(kMaxContacts) + " are read");
  for (size_t k = 0; k < contacts.size(); ++k) {
    const json& c = contacts[k];
    if (!c.is_object())
      line.fail("'contacts' entry " + std::to_string(k + 1) + " is not an object");
    ContactPart& part = est.contacts[k];
    if (!c.contains("id") || c["id"].is_null())
      line.fail("'contacts' entry " + std::to_string(k + 1) + ": missing 'id'");
    const double id = line.numberOf(c, "id", true);
    const double link = line.numberOf(c, "link", false);
    if (id != std::floor(id) || id < 1 || id > 1e9)
      line.fail("'contacts' entry " + std::to_string(k + 1) + ": 'id' is not a whole number >= 1");
    if (!std::isnan(link) && (link != std::floor(link) || link < 1 || link > dof))
      line.fail("'contacts' entry " + std::to_string(k + 1) + ": 'link' is not in 1.." +
                std::to_string(dof));
    part.id = static_cast<int>(id);
    part.link = std::isnan(link) ? 0 : static_cast<int>(link);
    if (c.contains("point") && !c["point"].is_null()) part.point = line.vec3(c, "point");
    if (c.contains("force") && !c["force"].is_null()) part.force = line.vec3(c, "force");
    part.t_start = line.numberOf(c, "t_start", false);
    part.t_peak = line.numberOf(c, "t_peak", false);
  }
  est.n_contacts = static_cast<int>(contacts.size());
  if (j.contains("separable") && !j["separable"].is_null() && !j["separable"].is_boolean())
    line.fail("'separable' is not true or false");
  est.separable =
      !j.contains("separable") || !j["separable"].is_boolean() || j["separable"].get<bool>();
}

FileEvent parseEvent(const json& j, const Line& line, int dof) {
  FileEvent f;
  Event& e = f.event;
  const double id = line.numberOf(j, "id", false);
  if (!std::isnan(id) && (id != std::floor(id) || id < 0 || id > 1e9))
    line.fail("'id' is not a whole number in 0..1e9");
  e.id = std::isnan(id) ? 0 : static_cast<int>(id);
  e.t_start = line.numberOf(j, "t_start", true);
  e.t_end = line.numberOf(j, "t_end", false);
  if (!std::isnan(e.t_end) && e.t_end < e.t_start) line.fail("'t_end' is before 't_start'");
  const double t_detect = line.numberOf(j, "t_detect", false);
  e.t_detect = std::isnan(t_detect) ? e.t_start : t_detect;
  const double link = line.numberOf(j, "link", false);
  // Checked as a double: a cast of 3.6e20 to int would be undefined (found by fuzz_report_events).
  if (!std::isnan(link) && (link != std::floor(link) || link < 0 || link > dof))
    line.fail("'link' " + j["link"].dump() + " is not a whole number in 0.." + std::to_string(dof));
  e.link = std::isnan(link) ? 0 : static_cast<int>(link);
  const double ratio = line.numberOf(j, "peak_ratio", false);
  e.peak_ratio = std::isnan(ratio) ? 0.0 : ratio;
  const double t_peak = line.numberOf(j, "t_peak", false);
  e.t_peak = std::isnan(t_peak) ? e.t_start : t_peak;
  e.peak_tau_ext.setZero(dof);
  if (j.contains("point") && !j["point"].is_null() && j.contains("force") &&
      !j["force"].is_null()) {
    ContactEstimate& est = f.estimate;
    est.valid = true;
    est.link = e.link;
    est.point = line.vec3(j, "point");
    est.force = line.vec3(j, "force");
    est.t = e.t_peak;
    est.rise_s = line.numberOf(j, "rise_s", false);
    if (est.rise_s < 0.0) line.fail("'rise_s' " + j["rise_s"].dump() + " is negative");
    if (j.contains("ambiguous") && !j["ambiguous"].is_null() && !j["ambiguous"].is_boolean())
      line.fail("'ambiguous' is not true or false");  // json::value would throw its own error
    est.ambiguous =
        j.contains("ambiguous") && j["ambiguous"].is_boolean() && j["ambiguous"].get<bool>();
    const double s = line.numberOf(j, "s", false);
    est.s = std::isnan(s) ? 0.0 : s;
    parseContacts(j, line, dof, est);
    parseLinkProbabilities(j, line, dof, est);
  }
  f.hardness = line.text(j, "hardness");
  f.motion = line.text(j, "motion");
  f.intent = line.text(j, "intent");
  return f;
}

}  // namespace

std::map<std::string, std::vector<FileEvent>> readEventsFile(
    const std::string& path, const std::vector<std::string>& recordings, int dof) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot be read");
  std::map<std::string, std::vector<FileEvent>> out;
  std::string text;
  for (long number = 1; std::getline(in, text); ++number) {
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const Line line{path, number};
    json j;
    try {
      j = json::parse(text);
    } catch (const json::exception& e) {
      line.fail(std::string("not JSON: ") + e.what());
    }
    if (!j.is_object()) line.fail("not a JSON object");
    std::string rec = line.text(j, "recording");
    if (recordings.size() == 1 && rec.empty()) rec = recordings.front();
    if (std::find(recordings.begin(), recordings.end(), rec) == recordings.end())
      line.fail(rec.empty() ? "no 'recording' (several recordings were given)"
                            : "'recording' " + rec + " is none of the recordings given");
    out[rec].push_back(parseEvent(j, line, dof));
  }
  return out;
}

}  // namespace proprio::report
