#include "core/model/urdf.h"

#include <tinyxml2.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

#include "proprio/core/error.h"

namespace proprio::detail {
namespace {

namespace fs = std::filesystem;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using tinyxml2::XMLElement;

// The file's name and how to say where in it something is.
struct Source {
  std::string file;
  std::string at(const XMLElement* e) const { return file + ":" + std::to_string(e->GetLineNum()); }
};

// The `count` numbers of attribute `attr` ("0 0.1 0.2"), or `fallback` where it is absent (an
// empty fallback: the attribute is required).
std::vector<double> numbers(const Source& src, const XMLElement* e, const char* attr, size_t count,
                            std::vector<double> fallback) {
  const char* text = e->Attribute(attr);
  if (!text && fallback.empty())
    throw Error(src.at(e) + ": <" + e->Name() + "> has no " + attr + " (" + std::to_string(count) +
                " number" + (count > 1 ? "s" : "") + ")");
  if (!text) return fallback;
  std::vector<double> out;
  const char* p = text;
  while (true) {
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
    if (!*p) break;
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p || !std::isfinite(v)) {
      out.clear();
      break;
    }
    out.push_back(v);
    p = end;
  }
  if (out.size() != count)
    throw Error(src.at(e) + ": <" + e->Name() + " " + attr + "=\"" + text + "\">: expected " +
                std::to_string(count) + " finite number" + (count > 1 ? "s" : ""));
  return out;
}

struct Pose {
  Matrix3d R = Matrix3d::Identity();
  Vector3d p = Vector3d::Zero();
};

// An <origin xyz rpy> child of `e` (URDF: R = Rz(yaw) Ry(pitch) Rx(roll)); identity without one.
Pose originOf(const Source& src, const XMLElement* e) {
  Pose pose;
  const XMLElement* o = e->FirstChildElement("origin");
  if (!o) return pose;
  const auto xyz = numbers(src, o, "xyz", 3, {0, 0, 0});
  const auto rpy = numbers(src, o, "rpy", 3, {0, 0, 0});
  pose.p = Vector3d(xyz[0], xyz[1], xyz[2]);
  pose.R =
      (Eigen::AngleAxisd(rpy[2], Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy[1], Vector3d::UnitY()) *
       Eigen::AngleAxisd(rpy[0], Vector3d::UnitX()))
          .toRotationMatrix();
  return pose;
}

std::map<std::string, UrdfLimits> readLimits(const Source& src, const XMLElement* robot) {
  std::map<std::string, UrdfLimits> out;
  for (const XMLElement* j = robot->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint")) {
    const char* name = j->Attribute("name");
    const XMLElement* lim = j->FirstChildElement("limit");
    if (!name || !lim) continue;
    UrdfLimits& l = out[name];
    if (lim->Attribute("velocity")) l.velocity = numbers(src, lim, "velocity", 1, {})[0];
    if (lim->Attribute("effort")) l.effort = numbers(src, lim, "effort", 1, {})[0];
  }
  return out;
}

// --- Meshes ------------------------------------------------------------------------------------

bool endsWithStl(const std::string& name) {
  if (name.size() < 4) return false;
  std::string ext = name.substr(name.size() - 4);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".stl";
}

// Where a mesh's filename points, as ROS and the URDF's own tools read it; empty if nowhere.
fs::path findMesh(const std::string& uri, const fs::path& urdf_dir) {
  std::error_code ec;
  auto found = [&](const fs::path& p) { return fs::is_regular_file(p, ec); };
  constexpr const char* kPackage = "package://";
  constexpr const char* kFile = "file://";
  if (uri.rfind(kFile, 0) == 0) return found(uri.substr(7)) ? fs::path(uri.substr(7)) : fs::path();
  if (uri.rfind(kPackage, 0) != 0) {
    const fs::path p = fs::path(uri).is_absolute() ? fs::path(uri) : urdf_dir / uri;
    return found(p) ? p : fs::path();
  }
  const std::string rest = uri.substr(std::strlen(kPackage));
  const size_t slash = rest.find('/');
  if (slash == std::string::npos) return {};
  const std::string package = rest.substr(0, slash), inside = rest.substr(slash + 1);
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
    std::stringstream ss(env);
    for (std::string dir; std::getline(ss, dir, ':');)
      if (!dir.empty()) roots.emplace_back(dir);
  }
  for (fs::path d = fs::absolute(urdf_dir, ec); !d.empty(); d = d.parent_path()) {
    roots.push_back(d);
    if (d == d.parent_path()) break;
  }
  for (const fs::path& root : roots) {  // a directory holding the package, or the package itself
    if (found(root / package / inside)) return root / package / inside;
    if (root.filename() == package && found(root / inside)) return root / inside;
  }
  return {};
}

// The vertices of an STL file, binary or ASCII; empty if it does not read as one.
std::vector<Vector3d> stlVertices(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<Vector3d> out;
  if (data.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, data.data() + 80, 4);
    if (data.size() == 84 + 50 * static_cast<size_t>(count)) {
      for (size_t t = 0; t < count; ++t)
        for (int v = 0; v < 3; ++v) {
          float xyz[3];
          std::memcpy(xyz, data.data() + 84 + 50 * t + 12 + 12 * v, sizeof xyz);
          out.emplace_back(xyz[0], xyz[1], xyz[2]);
        }
      return out;
    }
  }
  if (data.rfind("solid", 0) != 0) return out;
  std::istringstream text(data);
  for (std::string word; text >> word;) {
    if (word != "vertex") continue;
    Vector3d v;
    if (!(text >> v[0] >> v[1] >> v[2])) return {};
    out.push_back(v);
  }
  return out;
}

struct Capsule {
  Vector3d a, b;
  double radius;
};

// A capsule around points: its axis their principal axis, its radius the 90th percentile of
// their distances from it, its ends where the points end along it.
Capsule fitCapsule(const std::vector<Vector3d>& pts) {
  Vector3d c = Vector3d::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  Matrix3d cov = Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - c) * (p - c).transpose();
  const Vector3d axis = Eigen::SelfAdjointEigenSolver<Matrix3d>(cov).eigenvectors().col(2);
  double lo = 0.0, hi = 0.0;
  std::vector<double> r;
  r.reserve(pts.size());
  for (const auto& p : pts) {
    const double t = (p - c).dot(axis);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
    r.push_back((p - c - t * axis).norm());
  }
  const auto q90 = r.begin() + static_cast<long>(0.9 * static_cast<double>(r.size() - 1));
  std::nth_element(r.begin(), q90, r.end());
  const double radius = std::max(*q90, 1e-3);
  const double a = std::min(lo + radius, 0.5 * (lo + hi)), b = std::max(hi - radius, a);
  return {c + a * axis, c + b * axis, radius};
}

// --- Writing capsules --------------------------------------------------------------------------

std::string text3(const Vector3d& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", v[0], v[1], v[2]);
  return buf;
}

void addPrimitive(tinyxml2::XMLDocument& doc, XMLElement* link, const Vector3d& at,
                  const Vector3d& rpy, XMLElement* shape) {
  XMLElement* col = doc.NewElement("collision");
  XMLElement* origin = doc.NewElement("origin");
  origin->SetAttribute("xyz", text3(at).c_str());
  origin->SetAttribute("rpy", text3(rpy).c_str());
  XMLElement* geometry = doc.NewElement("geometry");
  geometry->InsertEndChild(shape);
  col->InsertEndChild(origin);
  col->InsertEndChild(geometry);
  link->InsertEndChild(col);
}

// A capsule as proprio's own URDFs write one: a cylinder between two spheres.
void addCapsule(tinyxml2::XMLDocument& doc, XMLElement* link, const Capsule& c) {
  const Vector3d ab = c.b - c.a;
  for (const Vector3d& end : {c.a, c.b}) {
    XMLElement* sphere = doc.NewElement("sphere");
    sphere->SetAttribute("radius", c.radius);
    addPrimitive(doc, link, end, Vector3d::Zero(), sphere);
    if (ab.norm() < 1e-6) return;  // one sphere
  }
  const Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), ab.normalized()).toRotationMatrix();
  const Vector3d ypr = R.eulerAngles(2, 1, 0);  // R = Rz(yaw) Ry(pitch) Rx(roll)
  XMLElement* cylinder = doc.NewElement("cylinder");
  cylinder->SetAttribute("radius", c.radius);
  cylinder->SetAttribute("length", ab.norm());
  addPrimitive(doc, link, 0.5 * (c.a + c.b), Vector3d(ypr[2], ypr[1], ypr[0]), cylinder);
}

// --- Links -------------------------------------------------------------------------------------

// What a link's geometry is built from beside its own elements.
struct LinkContext {
  const Source& src;
  fs::path dir;                                 // the URDF's directory
  std::map<std::string, Vector3d> segment_end;  // link → its first child joint's origin
  std::set<std::string> moving;                 // the child links of non-fixed joints
};

// A joint's type, name and the link at its `end` ("parent", "child"); "" where absent.
bool isFixed(const XMLElement* joint) {
  const char* type = joint->Attribute("type");
  return type && std::strcmp(type, "fixed") == 0;
}

std::string nameOf(const XMLElement* e) { return e->Attribute("name") ? e->Attribute("name") : ""; }

std::string linkOf(const XMLElement* joint, const char* end) {
  const XMLElement* e = joint->FirstChildElement(end);
  return e && e->Attribute("link") ? e->Attribute("link") : "";
}

LinkContext linkContext(const Source& src, const XMLElement* robot) {
  LinkContext ctx{src, fs::path(src.file).parent_path(), {}, {}};
  for (const XMLElement* j = robot->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint")) {
    const std::string parent = linkOf(j, "parent"), child = linkOf(j, "child");
    if (parent.empty() || child.empty()) continue;
    ctx.segment_end.emplace(parent, originOf(src, j).p);
    if (!isFixed(j)) ctx.moving.insert(child);
  }
  return ctx;
}

Capsule segmentCapsule(const LinkContext& ctx, const std::string& link) {
  const auto it = ctx.segment_end.find(link);
  const Vector3d end = it == ctx.segment_end.end() ? Vector3d::Zero() : it->second;
  return {Vector3d::Zero(), end, kSegmentCapsuleRadius};
}

std::string segmentNote(const std::string& link, const std::string& why) {
  char r[32];
  std::snprintf(r, sizeof r, "%g", kSegmentCapsuleRadius);
  return "link '" + link + "': " + why + ": a capsule of radius " + r +
         " m along the link's segment stands in";
}

// The capsule for one <mesh>: fitted to its vertices in the link's frame, or the segment's.
Capsule meshCapsule(const LinkContext& ctx, const std::string& link, const XMLElement* col,
                    const XMLElement* mesh, std::vector<std::string>& notes) {
  const char* uri = mesh->Attribute("filename");
  const std::string name = uri ? uri : "";
  const fs::path path = findMesh(name, ctx.dir);
  const std::vector<Vector3d> raw =
      !path.empty() && endsWithStl(name) ? stlVertices(path) : std::vector<Vector3d>();
  if (raw.size() < 3) {
    notes.push_back(segmentNote(
        link, "collision mesh '" + name + "' " +
                  (path.empty()         ? std::string("not found")
                   : !endsWithStl(name) ? std::string("is not an STL file (proprio reads STL)")
                                        : std::string("does not read as an STL file"))));
    return segmentCapsule(ctx, link);
  }
  const auto s = numbers(ctx.src, mesh, "scale", 3, {1, 1, 1});
  const Pose pose = originOf(ctx.src, col);
  std::vector<Vector3d> pts;
  pts.reserve(raw.size());
  for (const auto& v : raw)
    pts.push_back(pose.R * v.cwiseProduct(Vector3d(s[0], s[1], s[2])) + pose.p);
  const Capsule c = fitCapsule(pts);
  char fit[96];
  std::snprintf(fit, sizeof fit, "radius %.3g m, length %.3g m", c.radius, (c.b - c.a).norm());
  notes.push_back("link '" + link + "': a capsule fitted to collision mesh '" + name + "' (" +
                  std::to_string(raw.size()) + " vertices; " + fit + ")");
  return c;
}

// A <box size> as the capsule along its longest side.
Capsule boxCapsule(const LinkContext& ctx, const XMLElement* col, const XMLElement* box) {
  const auto s = numbers(ctx.src, box, "size", 3, {});
  const int longest = static_cast<int>(std::max_element(s.begin(), s.end()) - s.begin());
  double others = 0.0;
  for (int i = 0; i < 3; ++i) others += i == longest ? 0.0 : 0.25 * s[static_cast<size_t>(i)];
  const double radius = std::max(others, 1e-3);  // the mean half-width of the other two sides
  const Pose pose = originOf(ctx.src, col);
  const Vector3d axis = pose.R.col(longest);
  const double half = std::max(0.0, 0.5 * s[static_cast<size_t>(longest)] - radius);
  return {pose.p - half * axis, pose.p + half * axis, radius};
}

// One link: visuals dropped, meshes and boxes as capsules, a moving link without geometry given
// its segment's. Returns whether anything changed.
bool prepareLink(tinyxml2::XMLDocument& doc, XMLElement* link, const LinkContext& ctx,
                 std::vector<std::string>& notes) {
  const std::string name = link->Attribute("name") ? link->Attribute("name") : "";
  bool changed = false;
  while (XMLElement* v = link->FirstChildElement("visual")) {
    link->DeleteChild(v);
    changed = true;
  }
  std::vector<Capsule> capsules;
  int kept = 0;
  for (XMLElement* col = link->FirstChildElement("collision"); col;) {
    XMLElement* next = col->NextSiblingElement("collision");
    const XMLElement* geometry = col->FirstChildElement("geometry");
    const XMLElement* mesh = geometry ? geometry->FirstChildElement("mesh") : nullptr;
    const XMLElement* box = geometry ? geometry->FirstChildElement("box") : nullptr;
    if (mesh || box) {
      capsules.push_back(mesh ? meshCapsule(ctx, name, col, mesh, notes)
                              : boxCapsule(ctx, col, box));
      if (box) notes.push_back("link '" + name + "': its collision box as a capsule");
      link->DeleteChild(col);
    } else {
      ++kept;
    }
    col = next;
  }
  if (capsules.empty() && kept == 0 && ctx.moving.count(name)) {
    notes.push_back(segmentNote(name, "no collision geometry"));
    capsules.push_back(segmentCapsule(ctx, name));
  }
  for (const Capsule& c : capsules) addCapsule(doc, link, c);
  return changed || !capsules.empty();
}

// --- The arm's chain ---------------------------------------------------------------------------

// A joint made fixed at its zero (its link moves with its parent; MuJoCo fuses the two), said.
void holdFixed(XMLElement* joint, const std::string& why, std::vector<std::string>& notes) {
  joint->SetAttribute("type", "fixed");
  notes.push_back("joint '" + nameOf(joint) + "': " + why);
}

// The joints that do not move on their own: a prismatic one (a gripper's fingers; proprio's
// arms are chains of revolute joints) and one that mimics another.
bool holdDependentJoints(XMLElement* robot, std::vector<std::string>& notes) {
  bool changed = false;
  for (XMLElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const char* type = j->Attribute("type");
    const bool prismatic = type && std::strcmp(type, "prismatic") == 0;
    if (isFixed(j) || (!prismatic && !j->FirstChildElement("mimic"))) continue;
    holdFixed(j,
              prismatic ? "prismatic, held fixed at 0 (its link moves with its parent)"
                        : "mimics another, held fixed at 0",
              notes);
    changed = true;
  }
  return changed;
}

// The joints below each link, in the file's order.
using JointTree = std::map<std::string, std::vector<XMLElement*>>;

// How many moving joints the longest way down from `link` passes, each link's counted once
// (`memo`); a way back to a link on the way (a cycle), or one deeper than kMaxDepth links,
// counts no further (MuJoCo refuses such a file after).
int movingDepth(const JointTree& below, const std::string& link, std::map<std::string, int>& memo,
                std::set<std::string>& way) {
  constexpr size_t kMaxDepth = 1000;
  if (const auto m = memo.find(link); m != memo.end()) return m->second;
  const auto it = below.find(link);
  if (it == below.end() || way.size() >= kMaxDepth || !way.insert(link).second) return 0;
  int best = 0;
  for (const XMLElement* j : it->second)
    best = std::max(best, (isFixed(j) ? 0 : 1) + movingDepth(below, linkOf(j, "child"), memo, way));
  way.erase(link);
  return memo[link] = best;
}

// The arm is the chain of most moving joints from the root; it ends where two moving ways below
// a link are as long (a gripper's two fingers). A moving joint off it (the fingers, a side
// branch) is held fixed at 0.
bool fixJointsOffTheChain(XMLElement* robot, std::vector<std::string>& notes) {
  JointTree below;
  std::set<std::string> children;
  for (XMLElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    below[linkOf(j, "parent")].push_back(j);
    children.insert(linkOf(j, "child"));
  }
  std::string link;  // the root: the first link that is no joint's child
  for (const XMLElement* l = robot->FirstChildElement("link"); l && link.empty();
       l = l->NextSiblingElement("link"))
    if (!children.count(nameOf(l))) link = nameOf(l);
  std::set<const XMLElement*> chain;
  std::map<std::string, int> memo;
  for (std::set<std::string> seen; below.count(link) && seen.insert(link).second;) {
    XMLElement* next = nullptr;
    int best = -1, ties = 0;
    for (XMLElement* j : below.at(link)) {
      std::set<std::string> way;
      const int d = (isFixed(j) ? 0 : 1) + movingDepth(below, linkOf(j, "child"), memo, way);
      ties = d == best ? ties + 1 : d > best ? 0 : ties;
      if (d > best) std::tie(best, next) = std::make_pair(d, j);
    }
    if (ties > 0 && best > 0) break;  // two ways as long: the arm ends here
    chain.insert(next);
    link = linkOf(next, "child");
  }
  bool changed = false;
  for (XMLElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    if (isFixed(j) || chain.count(j)) continue;
    holdFixed(
        j, "off the arm's chain (a branch at link '" + linkOf(j, "parent") + "'), held fixed at 0",
        notes);
    changed = true;
  }
  return changed;
}

}  // namespace

PreparedUrdf prepareUrdf(const fs::path& file) {
  const Source src{file.string()};
  tinyxml2::XMLDocument doc;
  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
    throw Error(src.file + ":" + std::to_string(doc.ErrorLineNum()) + ": malformed XML (" +
                doc.ErrorName() + ")");
  XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw Error(src.file + ": no <robot> element (not a URDF)");
  PreparedUrdf out;
  out.limits = readLimits(src, robot);
  bool changed = holdDependentJoints(robot, out.notes);
  changed = fixJointsOffTheChain(robot, out.notes) || changed;
  const LinkContext ctx = linkContext(src, robot);
  for (XMLElement* link = robot->FirstChildElement("link"); link;
       link = link->NextSiblingElement("link"))
    changed = prepareLink(doc, link, ctx, out.notes) || changed;
  if (changed) {
    tinyxml2::XMLPrinter printer;  // the <robot> element alone (not what a file holds after it)
    robot->Accept(&printer);
    out.xml = printer.CStr();
  }
  return out;
}

}  // namespace proprio::detail
