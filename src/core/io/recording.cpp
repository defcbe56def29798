#include "proprio/core/recording.h"

#include "proprio/core/atomic_file.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/io/csv.h"
#include "core/io/recording_detail.h"
#include "proprio/core/error.h"
#include "proprio/core/robot_model.h"
#include "proprio/core/validate.h"

namespace proprio {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

RecordingMeta parseMeta(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open (is this a recording directory?)");
  std::stringstream text;
  text << in.rdbuf();
  return RecordingMeta::fromJson(text.str(), path);
}

}  // namespace

RecordingMeta RecordingMeta::fromJson(const std::string& text, const std::string& path) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(path + ": malformed JSON: " + e.what());
  }
  if (!j.is_object()) throw Error(path + ": top level must be a JSON object");
  RecordingMeta m;
  auto need = [&](const char* key) -> const json& {
    if (!j.contains(key)) throw Error(path + ": missing key '" + key + "'");
    return j.at(key);
  };
  auto bad = [&](const char* key, const std::string& why) {
    return Error(path + ": key '" + key + "' " + why + ", got " + j.at(key).dump());
  };
  if (!need("format").is_string() || j["format"] != "proprio-recording")
    throw bad("format", "must be \"proprio-recording\"");
  if (!need("version").is_number_integer() || j["version"] != 1) throw bad("version", "must be 1");
  if (!need("robot").is_string() || j["robot"].get<std::string>().empty())
    throw bad("robot", "must be a non-empty string");
  for (const char c : j["robot"].get<std::string>())
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      throw bad("robot", "must not hold control characters (NUL, newline, ...)");
  m.robot = j["robot"];
  if (!need("joints").is_number_integer() || j["joints"].get<long long>() < 1 ||
      j["joints"].get<long long>() > kMaxDof)
    throw bad("joints", "must be an integer in 1.." + std::to_string(kMaxDof));
  m.joints = j["joints"];
  if (!need("rate_hz").is_number() || !(j["rate_hz"].get<double>() > 0.0) ||
      !(j["rate_hz"].get<double>() <= 1e6))
    throw bad("rate_hz", "must be a positive number of at most 1e6 Hz");
  m.rate_hz = j["rate_hz"];
  if (!need("source").is_string() || (j["source"] != "simulation" && j["source"] != "robot"))
    throw bad("source", "must be \"simulation\" or \"robot\"");
  m.source = j["source"];
  if (j.contains("scenario")) {
    if (!j["scenario"].is_string()) throw bad("scenario", "must be a string");
    m.scenario = j["scenario"];
  }
  if (j.contains("seed") && !j["seed"].is_null()) {
    if (!j["seed"].is_number_integer() ||
        (j["seed"].is_number_unsigned() &&
         j["seed"].get<unsigned long long>() >
             static_cast<unsigned long long>(std::numeric_limits<long long>::max())))
      throw bad("seed", "must be an integer in -2^63..2^63-1 or null");
    m.seed = j["seed"].get<long long>();
  }
  if (!need("labelled").is_boolean()) throw bad("labelled", "must be true or false");
  m.labelled = j["labelled"];
  if (j.contains("notes") && j["notes"].is_string()) m.notes = j["notes"];
  if (j.contains("randomization")) {
    if (!j["randomization"].is_object()) throw bad("randomization", "must be an object");
    for (const auto& [key, value] : j["randomization"].items()) {
      if (!value.is_number())
        throw Error(path + ": key 'randomization'." + key + " must be a number, got " +
                    value.dump());
      m.randomization.emplace_back(key, value.get<double>());
    }
  }
  return m;
}

std::string RecordingMeta::toJson() const {
  json j = {{"format", format},     {"version", version},  {"robot", robot},
            {"joints", joints},     {"rate_hz", rate_hz},  {"source", source},
            {"scenario", scenario}, {"labelled", labelled}};
  j["seed"] = seed ? json(*seed) : json(nullptr);
  if (!notes.empty()) j["notes"] = notes;
  if (!randomization.empty()) {
    json r = json::object();
    for (const auto& [key, value] : randomization) r[key] = value;
    j["randomization"] = r;
  }
  return j.dump(2);
}

namespace {

// What a header that is not of this format looks like, said before any column is missed.
void checkHeaderLine(std::string_view line, const std::string& file) {
  if (line.find(',') == std::string::npos) {
    for (const char sep : {'\t', ';', ' '})
      if (line.find(sep) != std::string::npos)
        throw Error(file + ":1: the header has no comma but is separated by " +
                    (sep == '\t' ? std::string("tabs") : "'" + std::string(1, sep) + "'") + " ('" +
                    csv::printable(line) + "'); samples.csv is comma-separated");
  }
  for (const char c : line)
    if ((static_cast<unsigned char>(c) < 0x20 && c != '\r') || c == 0x7f)
      throw Error(file + ":1: the header holds a control byte ('" + csv::printable(line) + "')");
}

// Column indices of one group (q1..qn and the like): -1 where absent.
std::vector<int> group(const std::map<std::string, int>& cols, const std::string& prefix, int n) {
  std::vector<int> idx(static_cast<size_t>(n), -1);
  for (int j = 0; j < n; ++j) {
    auto it = cols.find(prefix + std::to_string(j + 1));
    if (it != cols.end()) idx[static_cast<size_t>(j)] = it->second;
  }
  return idx;
}

bool allAbsent(const std::vector<int>& g) {
  for (int i : g)
    if (i >= 0) return false;
  return true;
}

}  // namespace

std::string Recording::resolveRobot(const std::string& dir, const std::string& robot) {
  // A bare name (no '/' and no '.') names a built-in model; anything else is a file path.
  if (robot.find('/') == std::string::npos && robot.find('.') == std::string::npos) return robot;
  const fs::path p(robot);
  return p.is_absolute() ? robot : (fs::path(dir) / p).string();
}

Recording Recording::load(const std::string& dir, const std::function<void(double)>& progress) {
  Recording rec = detail::loadRecordingFiles(dir, progress);
  requireConsistent(rec, dir);  // the ground truth's checks that every command relies on
  return rec;
}

namespace {

// samples.csv read line by line: the header's columns once, then each line's sample, commands,
// trajectory and ground truth, every field checked and every error naming file:line:column.
class SamplesReader {
 public:
  SamplesReader(std::string file, Recording& rec) : file_(std::move(file)), rec_(rec) {
    n_ = rec.meta.joints;
  }

  void readHeader(std::string_view line) {
    if (line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);  // a UTF-8 byte-order mark
    checkHeaderLine(line, file_);
    split(line);
    for (size_t i = 0; i < f_.size(); ++i) {
      header_.emplace_back(f_[i]);
      std::string name(f_[i]);
      if (cols_.count(name))
        throw Error(file_ + ":1:" + std::to_string(i + 1) + ": duplicate column '" +
                    csv::printable(name) + "'");
      cols_[name] = static_cast<int>(i);
    }
    nfields_ = f_.size();
    header_line_ = line;
    c_t_ = required("t");
    c_traj_ = required("traj");
    c_q_.resize(static_cast<size_t>(n_));
    c_tau_.resize(static_cast<size_t>(n_));
    for (int j = 0; j < n_; ++j) {
      c_q_[static_cast<size_t>(j)] = required("q" + std::to_string(j + 1));
      c_tau_[static_cast<size_t>(j)] = required("tau" + std::to_string(j + 1));
    }
    // A joint beyond n in the file means meta.json and the data disagree.
    if (cols_.count("q" + std::to_string(n_ + 1)))
      throw Error(file_ + ":1: column 'q" + std::to_string(n_ + 1) +
                  "' present but meta.json says joints = " + std::to_string(n_));
    c_dq_ = group(cols_, "dq", n_);
    c_cmd_ = group(cols_, "q_cmd", n_);
    c_ext_ = group(cols_, "tau_ext_robot", n_);
    for (const auto* g : {&c_dq_, &c_cmd_, &c_ext_}) {
      if (!allAbsent(*g))
        for (int j = 0; j < n_; ++j)
          if ((*g)[static_cast<size_t>(j)] < 0)
            throw Error(file_ + ":1: joint group incomplete: column for joint " +
                        std::to_string(j + 1) + " missing");
    }
    rec_.has_q_cmd = !allAbsent(c_cmd_);
    if (rec_.meta.labelled) truthColumns();
  }

  // One data line (line number `lineno`); blank lines are skipped.
  void readLine(const std::string& line, long lineno) {
    lineno_ = lineno;
    if (line.empty() || line == "\r") return;
    split(line);
    if (f_.size() != nfields_)
      throw Error(file_ + ":" + std::to_string(lineno_) + ": " + std::to_string(f_.size()) +
                  " fields, the header has " + std::to_string(nfields_));
    Sample s = Sample::zeros(n_);
    s.t = num(c_t_);
    if (!rec_.samples.empty() && !(s.t > prev_t_))
      throw Error(file_ + ":" + std::to_string(lineno_) + ":" + std::to_string(c_t_ + 1) +
                  " (column 't'): time " + std::string(f_[static_cast<size_t>(c_t_)]) +
                  " is not after the previous sample's " + csv::formatDouble(prev_t_) +
                  " (time must strictly increase)");
    prev_t_ = s.t;
    for (int j = 0; j < n_; ++j) {
      s.q[j] = num(c_q_[static_cast<size_t>(j)]);
      s.tau[j] = num(c_tau_[static_cast<size_t>(j)]);
    }
    s.has_dq = readGroup(c_dq_, s.dq);
    s.has_tau_ext_robot = readGroup(c_ext_, s.tau_ext_robot);
    if (rec_.has_q_cmd) {
      JointVector cmd;
      if (!readGroup(c_cmd_, cmd)) cmd.setConstant(n_, std::numeric_limits<double>::quiet_NaN());
      rec_.q_cmd.push_back(cmd);
    }
    rec_.traj.push_back(
        csv::parseInt(f_[static_cast<size_t>(c_traj_)], {file_, lineno_, c_traj_ + 1, "traj"}));
    if (rec_.meta.labelled) rec_.truth.push_back(readTruth());
    rec_.samples.push_back(std::move(s));
  }

 private:
  struct TruthCols {
    int contact = -1, n_contacts = -1, link = -1, px = -1, py = -1, pz = -1, fx = -1, fy = -1,
        fz = -1, s = -1, hardness = -1, motion = -1, intent = -1, event = -1, contact_id = -1;
  };
  // A further contact's columns (link_K, px_K … fz_K, contact_id_K), K = 2, 3, …
  struct FurtherCols {
    int k = 2;
    int link = -1, px = -1, py = -1, pz = -1, fx = -1, fy = -1, fz = -1, id = -1;
  };

  void split(std::string_view line) {
    if (const char* why = csv::splitLine(line, f_, scratch_))
      throw Error(file_ + ":" + std::to_string(lineno_) + ":" + std::to_string(f_.size() + 1) +
                  ": " + why + " ('" + csv::printable(line) + "')");
  }

  int required(const std::string& name) const {
    auto it = cols_.find(name);
    if (it == cols_.end())
      throw Error(file_ + ":1: missing column '" + name + "' (meta.json says joints = " +
                  std::to_string(n_) + "; the header has '" + csv::printable(header_line_) + "')");
    return it->second;
  }
  int optional(const char* name) const {
    auto it = cols_.find(name);
    return it == cols_.end() ? -1 : it->second;
  }

  void truthColumns() {
    tc_.contact = required("contact");
    tc_.link = required("link");
    tc_.event = required("event");
    tc_.n_contacts = optional("n_contacts");
    tc_.px = optional("px");
    tc_.py = optional("py");
    tc_.pz = optional("pz");
    tc_.fx = optional("fx");
    tc_.fy = optional("fy");
    tc_.fz = optional("fz");
    tc_.s = optional("s");
    tc_.hardness = optional("hardness");
    tc_.motion = optional("motion");
    tc_.intent = optional("intent");
    tc_.contact_id = optional("contact_id");
    for (int k = 2; k <= kMaxDof + 1; ++k) {
      const std::string K = "_" + std::to_string(k);
      FurtherCols c;
      c.k = k;
      c.link = optional(("link" + K).c_str());
      if (c.link < 0) break;
      c.px = optional(("px" + K).c_str());
      c.py = optional(("py" + K).c_str());
      c.pz = optional(("pz" + K).c_str());
      c.fx = optional(("fx" + K).c_str());
      c.fy = optional(("fy" + K).c_str());
      c.fz = optional(("fz" + K).c_str());
      c.id = optional(("contact_id" + K).c_str());
      further_.push_back(c);
    }
  }

  // A non-negative integer of an optional column, 0 when absent or empty.
  int count(int c, const std::string& name) const {
    if (c < 0 || missing(c)) return 0;
    const long long v = csv::parseInt(f_[static_cast<size_t>(c)], at(c, name.c_str()));
    if (v < 0 || v > 1000000) throw Error(at(c, name.c_str()).str() + ": must be >= 0");
    return static_cast<int>(v);
  }

  // The further contacts of this line: a set whose link is empty is absent; a set with a link
  // needs its point and force.
  void readFurther(TruthSample& ts) const {
    for (const FurtherCols& c : further_) {
      const std::string K = "_" + std::to_string(c.k);
      if (missing(c.link)) continue;
      ContactLabel l;
      const long long link =
          csv::parseInt(f_[static_cast<size_t>(c.link)], at(c.link, ("link" + K).c_str()));
      if (link < 1 || link > n_)
        throw Error(at(c.link, ("link" + K).c_str()).str() + ": must be in 1.." +
                    std::to_string(n_) + ", got " + std::to_string(link));
      l.link = static_cast<int>(link);
      if (!vec3(c.px, c.py, c.pz, l.point) || !vec3(c.fx, c.fy, c.fz, l.force))
        throw Error(at(c.link, ("link" + K).c_str()).str() + ": contact " + std::to_string(c.k) +
                    " has a link but no point (px" + K + "…) or force (fx" + K + "…)");
      l.id = count(c.id, "contact_id" + K);
      ts.further.push_back(l);
    }
  }

  csv::Where at(int c, const char* name) const { return {file_, lineno_, c + 1, name}; }
  double num(int c) const {
    return csv::parseDouble(f_[static_cast<size_t>(c)],
                            {file_, lineno_, c + 1, header_[static_cast<size_t>(c)]});
  }
  // Whether column c (of a column that may be empty) holds no value in this line.
  bool missing(int c) const { return csv::isMissing(f_[static_cast<size_t>(c)]); }
  std::string text(int c) const {
    return c < 0 || missing(c) ? std::string() : std::string(f_[static_cast<size_t>(c)]);
  }
  // Reads one optional group: all fields empty -> false; all numbers -> true; a mix -> error.
  bool readGroup(const std::vector<int>& g, JointVector& out) const {
    if (allAbsent(g)) return false;
    int empty = 0;
    for (int j = 0; j < n_; ++j) empty += missing(g[static_cast<size_t>(j)]) ? 1 : 0;
    if (empty == n_) return false;
    out.resize(n_);
    for (int j = 0; j < n_; ++j) out[j] = num(g[static_cast<size_t>(j)]);
    return true;
  }

  bool vec3(int a, int b, int c, Eigen::Vector3d& out) const {
    if (a < 0 || b < 0 || c < 0) return false;
    if (missing(a) && missing(b) && missing(c)) return false;
    out = {num(a), num(b), num(c)};
    return true;
  }

  void oneOf(const std::string& v, int c, const char* name,
             std::initializer_list<const char*> ok) const {
    if (v.empty()) return;
    for (const char* o : ok)
      if (v == o) return;
    throw Error(at(c, name).str() + ": unknown value '" + csv::printable(v) + "'");
  }

  TruthSample readTruth() const {
    TruthSample ts;
    const long long contact =
        csv::parseInt(f_[static_cast<size_t>(tc_.contact)], at(tc_.contact, "contact"));
    if (contact != 0 && contact != 1)
      throw Error(at(tc_.contact, "contact").str() + ": must be 0 or 1, got " +
                  std::to_string(contact));
    ts.contact = contact == 1;
    const long long link = csv::parseInt(f_[static_cast<size_t>(tc_.link)], at(tc_.link, "link"));
    if (link < 0 || link > n_)
      throw Error(at(tc_.link, "link").str() + ": must be in 0.." + std::to_string(n_) + ", got " +
                  std::to_string(link));
    ts.link = static_cast<int>(link);
    const long long ev = csv::parseInt(f_[static_cast<size_t>(tc_.event)], at(tc_.event, "event"));
    if (ev < 0) throw Error(at(tc_.event, "event").str() + ": must be >= 0");
    ts.event = static_cast<int>(ev);
    if (tc_.n_contacts >= 0 && !missing(tc_.n_contacts))
      ts.n_contacts = static_cast<int>(
          csv::parseInt(f_[static_cast<size_t>(tc_.n_contacts)], at(tc_.n_contacts, "n_contacts")));
    else
      ts.n_contacts = ts.contact ? 1 : 0;
    ts.has_point = vec3(tc_.px, tc_.py, tc_.pz, ts.point);
    ts.has_force = vec3(tc_.fx, tc_.fy, tc_.fz, ts.force);
    if (tc_.s >= 0 && !missing(tc_.s)) {
      ts.s = num(tc_.s);
      ts.has_s = true;
    }
    ts.hardness = text(tc_.hardness);
    ts.motion = text(tc_.motion);
    ts.intent = text(tc_.intent);
    oneOf(ts.hardness, tc_.hardness, "hardness", {"hard", "soft"});
    oneOf(ts.motion, tc_.motion, "motion", {"static", "dynamic"});
    oneOf(ts.intent, tc_.intent, "intent", {"accidental", "intended"});
    ts.contact_id = count(tc_.contact_id, "contact_id");
    readFurther(ts);
    return ts;
  }

  const std::string file_;
  Recording& rec_;
  int n_ = 0;
  std::vector<std::string_view> f_;
  std::string scratch_;  // the text of the line's quoted fields, which f_ may view
  std::map<std::string, int> cols_;
  std::vector<std::string> header_;  // column names, for error messages
  std::string header_line_;
  size_t nfields_ = 0;
  int c_t_ = -1, c_traj_ = -1;
  std::vector<int> c_q_, c_tau_, c_dq_, c_cmd_, c_ext_;
  TruthCols tc_;
  std::vector<FurtherCols> further_;
  long lineno_ = 1;
  double prev_t_ = 0.0;
};

}  // namespace

Recording detail::loadRecordingFiles(const std::string& dir,
                                     const std::function<void(double)>& progress) {
  if (!fs::is_directory(dir))
    throw Error(dir +
                ": not a directory (a recording is a directory with meta.json and samples.csv)");
  Recording rec;
  rec.meta = parseMeta((fs::path(dir) / "meta.json").string());
  const std::string file = (fs::path(dir) / "samples.csv").string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file + ": cannot open");
  const double total_bytes = static_cast<double>(fs::file_size(file));
  double bytes = 0.0, next_report = 0.0;
  std::string line;
  if (!std::getline(in, line)) throw Error(file + ":1: empty file, a header row is required");
  SamplesReader reader(file, rec);
  reader.readHeader(line);
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    bytes += static_cast<double>(line.size() + 1);
    if (progress && bytes >= next_report) {
      progress(bytes / total_bytes);
      next_report = bytes + 0.01 * total_bytes;
    }
    reader.readLine(line, lineno);
  }
  if (rec.samples.empty()) throw Error(file + ": no samples after the header");
  return rec;
}

namespace {

// What save() is about to write must load again: samples, sizes, finite values, rising time.
void checkWritable(const Recording& rec, const std::string& dir) {
  const int n = rec.meta.joints;
  const std::string where = dir + ": not written: ";
  if (rec.samples.empty()) throw Error(where + "the recording has no samples");
  if (rec.traj.size() != rec.samples.size() ||
      (rec.meta.labelled && rec.truth.size() != rec.samples.size()) ||
      (rec.has_q_cmd && rec.q_cmd.size() != rec.samples.size()))
    throw Error(where + "per-sample columns of different lengths");
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    const Sample& s = rec.samples[i];
    const Status st = checkSample(s, n);
    if (st != Status::kOk)
      throw Error(where + "sample " + std::to_string(i) + " (t = " + csv::formatDouble(s.t) +
                  "): " + toString(st));
    if (i > 0 && !(s.t > rec.samples[i - 1].t))
      throw Error(where + "sample " + std::to_string(i) + ": time " + csv::formatDouble(s.t) +
                  " does not increase");
  }
}

}  // namespace

void Recording::save(const std::string& dir) const {
  const int n = meta.joints;
  checkWritable(*this, dir);
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw Error(dir + ": exists and is not a directory (a recording is a directory)");
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the directory: " + ec.message());
  AtomicFile meta_file((fs::path(dir) / "meta.json").string(), AtomicFile::Target::kRegular);
  AtomicFile csv_file((fs::path(dir) / "samples.csv").string(), AtomicFile::Target::kRegular);
  meta_file.write(meta.toJson() + "\n");
  {
    bool any_dq = false, any_ext = false;
    for (const auto& s : samples) {
      any_dq |= s.has_dq;
      any_ext |= s.has_tau_ext_robot;
    }
    std::string h = "t,traj";
    auto hdr = [&](const char* p) {
      for (int j = 1; j <= n; ++j) h += std::string(",") + p + std::to_string(j);
    };
    hdr("q");
    if (any_dq) hdr("dq");
    if (has_q_cmd) hdr("q_cmd");
    hdr("tau");
    if (any_ext) hdr("tau_ext_robot");
    // The several-contacts columns only where a sample has a further contact or an id.
    size_t further = 0;
    bool ids = false;
    if (meta.labelled)
      for (const TruthSample& t : truth) {
        further = std::max(further, t.further.size());
        ids |= t.contact_id > 0;
      }
    if (meta.labelled) {
      h += ",contact,n_contacts,link,px,py,pz,fx,fy,fz,s,hardness,motion,intent,event";
      for (size_t k = 2; k < further + 2; ++k) {
        const std::string K = "_" + std::to_string(k);
        for (const char* c : {"link", "px", "py", "pz", "fx", "fy", "fz"}) h += "," + (c + K);
      }
      if (ids || further > 0) {
        h += ",contact_id";
        for (size_t k = 2; k < further + 2; ++k) h += ",contact_id_" + std::to_string(k);
      }
    }
    csv_file.write(h + "\n");
    std::string row;
    for (size_t i = 0; i < samples.size(); ++i) {
      const Sample& s = samples[i];
      row.clear();
      row += csv::formatDouble(s.t);
      row += "," + std::to_string(i < traj.size() ? traj[i] : 0);
      auto vec = [&](const JointVector& v, bool present) {
        for (int j = 0; j < n; ++j) {
          row += ',';
          if (present) row += csv::formatDouble(v[j]);
        }
      };
      vec(s.q, true);
      if (any_dq) vec(s.dq, s.has_dq);
      if (has_q_cmd) vec(q_cmd[i], q_cmd[i].allFinite());
      vec(s.tau, true);
      if (any_ext) vec(s.tau_ext_robot, s.has_tau_ext_robot);
      if (meta.labelled) {
        const TruthSample& t = truth[i];
        row += "," + std::to_string(t.contact ? 1 : 0) + "," + std::to_string(t.n_contacts) + "," +
               std::to_string(t.link);
        auto v3 = [&](const Eigen::Vector3d& v, bool present) {
          for (int k = 0; k < 3; ++k) {
            row += ',';
            if (present) row += csv::formatDouble(v[k]);
          }
        };
        v3(t.point, t.has_point);
        v3(t.force, t.has_force);
        row += ',';
        if (t.has_s) row += csv::formatDouble(t.s);
        row += "," + t.hardness + "," + t.motion + "," + t.intent + "," + std::to_string(t.event);
        auto count = [&](int v) {
          row += ',';
          if (v > 0) row += std::to_string(v);
        };
        for (size_t k = 0; k < further; ++k) {
          const bool present = k < t.further.size();
          if (present)
            row += "," + std::to_string(t.further[k].link);
          else
            row += ',';
          v3(present ? t.further[k].point : Eigen::Vector3d::Zero(), present);
          v3(present ? t.further[k].force : Eigen::Vector3d::Zero(), present);
        }
        if (ids || further > 0) {
          count(t.contact_id);
          for (size_t k = 0; k < further; ++k) count(k < t.further.size() ? t.further[k].id : 0);
        }
      }
      row += '\n';
      csv_file.write(row);
    }
  }
  csv_file.commit();
  meta_file.commit();
}

}  // namespace proprio
