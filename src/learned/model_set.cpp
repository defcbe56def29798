#include "learned/model_set.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "proprio/core/error.h"
#include "proprio/core/estimator.h"

namespace proprio::learn {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "proprio-detection-models";

// Reads the model.json of one set, naming its path in every error.
class MetaReader {
 public:
  MetaReader(const json& j, std::string path) : j_(j), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& what) const { throw Error(path_ + ": " + what); }
  // A key as messages name it: 'key'.
  static std::string q(const char* key) {
    std::string s(1, '\'');
    s.append(key).push_back('\'');
    return s;
  }

  const json* find(const char* key) const {
    const auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }
  std::string text(const char* key, const std::string& fallback) const {
    const json* v = find(key);
    if (!v) return fallback;
    if (!v->is_string()) fail(q(key) + " must be a string, got " + v->dump());
    return v->get<std::string>();
  }
  long long integer(const char* key, long long fallback, long long lo, long long hi) const {
    const json* v = find(key);
    if (!v) return fallback;
    if (!v->is_number_integer() || v->get<long long>() < lo || v->get<long long>() > hi)
      fail(q(key) + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
           "], got " + v->dump());
    return v->get<long long>();
  }
  double number(const char* key, double fallback, double lo, double hi) const {
    const json* v = find(key);
    if (!v) return fallback;
    if (!v->is_number() || !(v->get<double>() >= lo) || !(v->get<double>() <= hi))
      fail(q(key) + " must be a number in [" + json(lo).dump() + ", " + json(hi).dump() +
           "], got " + v->dump());
    return v->get<double>();
  }
  std::vector<std::string> texts(const char* key) const {
    const json* v = find(key);
    if (!v) return {};
    if (!v->is_array()) fail(q(key) + " must be an array of strings");
    std::vector<std::string> out;
    for (const json& e : *v) {
      if (!e.is_string()) fail(q(key) + " holds " + e.dump() + ", not a string");
      out.push_back(e.get<std::string>());
    }
    return out;
  }
  // A feature definition: format 2 its integer version, format 1 its sentence.
  // `what` starts the refusal: "" (the per-sample models), "isolation models ", ...
  void features(int version, const char* version_key, const char* name_key, int expected,
                const char* sentence, const char* what) const {
    if (version >= 2) {
      const long long v = integer(version_key, -1, -1, std::numeric_limits<int>::max());
      if (v != expected)
        fail(std::string(what) + "trained on feature version " + std::to_string(v) +
             ", this build computes version " + std::to_string(expected) + " (train again)");
      return;
    }
    const std::string name = text(name_key, "?");
    if (name != sentence)
      fail(std::string(what) + "trained on features '" + name + "', this build computes '" +
           sentence + "'" + (std::string(name_key) == "features" ? "" : " (train again)"));
  }
  const json& j() const { return j_; }
  const std::string& path() const { return path_; }

 private:
  const json& j_;
  std::string path_;
};

std::vector<float> floats(const json& j, const char* key) {
  return j.at(key).get<std::vector<float>>();
}

void readIdentity(const MetaReader& r, ModelSetMeta& m, const RobotModel& model) {
  if (r.text("format", "") != kFormat) r.fail("not a proprio detection model set");
  m.version = static_cast<int>(r.integer("version", 1, 1, std::numeric_limits<int>::max()));
  if (m.version > ModelSetMeta::kFormatVersion)
    r.fail("model set format version " + std::to_string(m.version) +
           ", written by a newer proprio (this build reads up to " +
           std::to_string(ModelSetMeta::kFormatVersion) + ")");
  const json* robot = r.find("robot");
  const json* joints = r.find("joints");
  m.robot = robot && robot->is_string() ? robot->get<std::string>() : "?";
  m.joints = joints && joints->is_number_integer() ? joints->get<int>() : 0;
  if (m.robot != model.name() || m.joints != model.dof())
    r.fail("trained for robot '" + m.robot + "' (" + std::to_string(m.joints) + " joints), not '" +
           model.name() + "'");
  r.features(m.version, "feature_version", "features", kFeatureVersion, kFeatureName, "");
  m.feature_version = kFeatureVersion;
  const int n = model.dof();
  m.feature_count = static_cast<int>(r.integer("feature_count", 2 * n + 1, 2 * n + 1, 2 * n + 1));
  checkScaler(r.j(), "mean", "scale", m.feature_count, r.path());
  m.mean = floats(r.j(), "mean");
  m.scale = floats(r.j(), "scale");
}

void readTraining(const MetaReader& r, ModelSetMeta& m) {
  m.window_s = r.number("window_s", 0.02, 0.0, 10.0);
  if (!(m.window_s > 0.0)) r.fail("'window_s' must be a number in (0, 10] s, got 0");
  m.estimator = r.text("estimator", "momentum");
  try {
    (void)parseEstimatorKind(m.estimator);
  } catch (const Error& e) {
    r.fail("'estimator': " + std::string(e.what()));
  }
  const json* c = r.find("calibration");
  if (c && !c->is_null() && !c->is_object())
    r.fail("'calibration' must be null or a calibration object, got " + c->dump());
  m.calibration = c ? *c : json(nullptr);
  m.seed = static_cast<unsigned long long>(
      r.integer("seed", 1, 0, std::numeric_limits<long long>::max()));
  m.train_share = r.number("train_share", 0.6, 0.0, 1.0);
  m.validation_share = r.number("validation_share", 0.2, 0.0, 1.0);
  if (m.train_share + m.validation_share > 1.0 + 1e-12)
    r.fail("'train_share' + 'validation_share' exceed 1");
  m.train_samples = r.integer("train_samples", 0, 0, std::numeric_limits<long long>::max());
  m.train_samples_knn_svm =
      r.integer("train_samples_knn_svm", 0, 0, std::numeric_limits<long long>::max());
  m.learners = r.texts("learners");
  m.data = r.texts("data");
  const json* svm = r.find("svm_selection");
  m.svm_selection = svm ? *svm : json::array();
  m.forest_share = r.number("forest_share", 0.5, 0.0, 1.0);
  const json* forest = r.find("forest_selection");
  m.forest_selection = forest ? *forest : json::array();
}

void readIsolation(const MetaReader& r, ModelSetMeta& m, int n) {
  if (!r.find("isolation_mean")) return;
  r.features(m.version, "isolation_feature_version", "isolation_features", kIsolationFeatureVersion,
             kIsolationFeatureName, "isolation models ");
  const int count = IsolationFeatures::featureCount(n);
  const json* c = r.find("isolation_feature_count");
  if (!c || !c->is_number_integer() || c->get<long long>() != count)
    r.fail("'isolation_feature_count' must be " + std::to_string(count) + " for " +
           std::to_string(n) + " joints, got " + (c ? c->dump() : std::string("nothing")));
  checkScaler(r.j(), "isolation_mean", "isolation_scale", count, r.path());
  m.isolation_feature_count = count;
  m.isolation_mean = floats(r.j(), "isolation_mean");
  m.isolation_scale = floats(r.j(), "isolation_scale");
}

void readHardness(const MetaReader& r, ModelSetMeta& m, int n) {
  const json* h = r.find("hardness");
  if (!h) return;
  if (!h->is_object()) r.fail("'hardness' must be an object of placements");
  for (const auto& [placement, entry] : h->items()) {
    if (!entry.is_object()) r.fail("'hardness'." + placement + " must be an object");
    // Its errors read "PATH: 'hardness.PLACEMENT': 'mean' has ...".
    checkScaler(entry, "mean", "scale", kFftBins * n, r.path() + ": 'hardness." + placement + "'");
    HardnessEntry& out = m.hardness[placement];
    out.mean = floats(entry, "mean");
    out.scale = floats(entry, "scale");
    out.stats = entry;
    out.stats.erase("mean");
    out.stats.erase("scale");
  }
  m.hardness_default = r.text("hardness_default", "");
  if (!m.hardness_default.empty() && !m.hardness.count(m.hardness_default))
    r.fail("'hardness_default' names '" + m.hardness_default + "', which 'hardness' lacks");
}

void readEventClasses(const MetaReader& r, ModelSetMeta& m) {
  const json* ec = r.find("event_classes");
  m.event_classes_listed = ec != nullptr;
  if (!ec || ec->empty()) return;
  if (!ec->is_object()) r.fail("'event_classes' must be an object of classes");
  r.features(m.version, "event_feature_version", "event_features", kEventFeatureVersion,
             kEventFeatureName, "event classes ");
  for (const auto& [cls, horizons] : ec->items()) {
    if (!horizons.is_object()) r.fail("'event_classes'." + cls + " must be an object");
    for (const auto& [h, entry] : horizons.items()) {
      const std::string where = "'event_classes'." + cls + "." + h;
      if (!entry.is_object() || !entry.contains("file") || !entry["file"].is_string())
        r.fail(where + " must be an object with a 'file' string");
      const std::string file = entry["file"].get<std::string>();
      if (file.empty() || file == "." || file == ".." || file.find('/') != std::string::npos)
        r.fail(where + ".file must name a file of the set, got '" + file + "'");
      EventClassEntry& out = m.event_classes[cls][h];
      out.file = file;
      out.horizon_s = MetaReader(entry, r.path()).number("horizon_s", 0.0, 0.0, 3600.0);
      out.stats = entry;
      out.stats.erase("file");
      out.stats.erase("horizon_s");
    }
  }
}

}  // namespace

void checkScaler(const json& meta, const char* mean, const char* scale, int count,
                 const std::string& path) {
  for (const char* key : {mean, scale}) {
    if (!meta.contains(key) || !meta[key].is_array())
      throw Error(path + ": '" + key + "' must be an array of " + std::to_string(count) +
                  " numbers");
    const json& a = meta[key];
    if (static_cast<long long>(a.size()) != count)
      throw Error(path + ": '" + key + "' has " + std::to_string(a.size()) +
                  " entries, the features have " + std::to_string(count));
    for (size_t i = 0; i < a.size(); ++i) {
      // Read as floats: beyond a float's range is as bad as infinite.
      const bool ok = a[i].is_number() && std::isfinite(a[i].get<double>()) &&
                      std::abs(a[i].get<double>()) <= std::numeric_limits<float>::max() &&
                      (key != scale || static_cast<float>(a[i].get<double>()) != 0.0f);
      if (!ok)
        throw Error(path + ": '" + key + "'[" + std::to_string(i) + "] = " + a[i].dump() +
                    (key == scale ? " is not a finite non-zero number" : " is not finite"));
    }
  }
}

ModelSetMeta ModelSetMeta::fromJson(const json& j, const std::string& path,
                                    const RobotModel& model) {
  if (!j.is_object()) throw Error(path + ": top level must be a JSON object");
  const MetaReader r(j, path);
  ModelSetMeta m;
  try {
    readIdentity(r, m, model);
    readTraining(r, m);
    readIsolation(r, m, model.dof());
    readHardness(r, m, model.dof());
    readEventClasses(r, m);
  } catch (const json::exception& e) {  // a value of the wrong type inside an array
    throw Error(path + ": " + e.what());
  }
  return m;
}

ModelSetMeta ModelSetMeta::read(const std::string& dir, const RobotModel& model) {
  const std::filesystem::path path = std::filesystem::path(dir) / "model.json";
  std::ifstream in(path);
  if (!in) throw Error(path.string() + ": cannot open (a model set from proprio train)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw Error(path.string() + ": " + e.what());
  }
  return fromJson(j, path.string(), model);
}

json ModelSetMeta::toJson() const {
  json hardness_json = json::object();
  for (const auto& [placement, e] : hardness) {
    json h = e.stats.is_object() ? e.stats : json::object();
    h["mean"] = e.mean;
    h["scale"] = e.scale;
    hardness_json[placement] = h;
  }
  json classes = json::object();
  for (const auto& [cls, horizons] : event_classes)
    for (const auto& [h, e] : horizons) {
      json x = e.stats.is_object() ? e.stats : json::object();
      x["file"] = e.file;
      x["horizon_s"] = e.horizon_s;
      classes[cls][h] = x;
    }
  json j = {{"format", kFormat},
            {"version", version},
            {"robot", robot},
            {"joints", joints},
            {"features", kFeatureName},
            {"feature_version", feature_version},
            {"feature_count", feature_count},
            {"mean", mean},
            {"scale", scale},
            {"window_s", window_s},
            {"estimator", estimator},
            {"calibration", calibration},
            {"seed", seed},
            {"train_share", train_share},
            {"validation_share", validation_share},
            {"train_samples", train_samples},
            {"train_samples_knn_svm", train_samples_knn_svm},
            {"learners", learners},
            {"data", data},
            {"svm_selection", svm_selection},
            {"forest_share", forest_share},
            {"forest_selection", forest_selection},
            {"hardness", hardness_json},
            {"hardness_default", hardness_default},
            {"event_features", kEventFeatureName},
            {"event_feature_version", event_feature_version},
            {"event_classes", classes}};
  if (isolation_feature_count > 0) {
    j["isolation_features"] = kIsolationFeatureName;
    j["isolation_feature_version"] = isolation_feature_version;
    j["isolation_feature_count"] = isolation_feature_count;
    j["isolation_mean"] = isolation_mean;
    j["isolation_scale"] = isolation_scale;
  }
  return j;
}

const EventClassEntry* ModelSetMeta::eventClass(const std::string& cls,
                                                const std::string& horizon) const {
  const auto c = event_classes.find(cls);
  if (c == event_classes.end()) return nullptr;
  const auto h = c->second.find(horizon);
  return h == c->second.end() ? nullptr : &h->second;
}

}  // namespace proprio::learn
