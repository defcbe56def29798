// The simulation's scene: the robot's MuJoCo model with the obstacles, and the model error of
// the simulated robot.
#include "sim/simulation.h"

namespace proprio {
namespace simulation {

// Scene: the robot model's MJCF plus the obstacles, loaded through MuJoCo's virtual file system.
mjModel* loadScene(const RobotModel& nominal) {
  std::string xml;
  const fs::path path(nominal.path());
  if (path.extension() == ".urdf") {
    // MuJoCo converts the URDF; save what it compiled as MJCF. mj_saveLastXML writes the last
    // model the parser loaded in this process, so the URDF is loaded again right before it,
    // under the lock every load holds (a scene loaded since, or another thread's, would be
    // saved instead).
    // The URDF as RobotModel compiled it: its geometry prepared (model/urdf.h).
    const detail::PreparedUrdf prepared = detail::prepareUrdf(path);
    std::array<char, 1000> err{};
    const fs::path tmp =
        fs::temp_directory_path() / ("proprio_urdf_" + std::to_string(::getpid()) + ".xml");
    {
      std::lock_guard<std::mutex> lock(detail::mujocoXmlMutex());
      mjModel* urdf =
          detail::loadModelFileLocked(path, prepared.xml, err.data(), static_cast<int>(err.size()));
      if (!urdf) throw Error("simulator: " + path.string() + " does not load: " + err.data());
      const int saved = mj_saveLastXML(tmp.c_str(), urdf, err.data(), static_cast<int>(err.size()));
      mj_deleteModel(urdf);
      if (!saved) throw Error("simulator: cannot write " + tmp.string() + ": " + err.data());
    }
    std::ifstream in(tmp);
    std::stringstream ss;
    ss << in.rdbuf();
    xml = ss.str();
    fs::remove(tmp);
  } else {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    xml = ss.str();
  }
  const size_t end = xml.rfind("</worldbody>");
  if (end == std::string::npos) throw Error("simulator: " + path.string() + " has no <worldbody>");
  xml.insert(end, kObstacleXml);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const std::string name = "proprio_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(xml.size())) != 0)
    throw Error("simulator: cannot create the scene in MuJoCo's virtual file system");
  const int id = mj_findFileVFS(vfs.get(), name.c_str());
  std::memcpy(vfs->filedata[id], xml.data(), xml.size());
  std::array<char, 1000> err{};
  mjModel* m = detail::loadXml(name.c_str(), vfs.get(), err.data(), static_cast<int>(err.size()));
  mj_deleteVFS(vfs.get());
  if (!m) throw Error("simulator: scene for '" + nominal.name() + "' does not load: " + err.data());
  return m;
}

// The simulated robot differs from the nominal one: link masses, centres of mass, a payload.
void applyModelError(mjModel* m, const RobotModel& nominal, const SimulationOptions& o) {
  std::mt19937_64 rng(o.robot_seed * 7919 + 17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 1; k <= nominal.dof(); ++k) {
    const int b = nominal.linkBody(k);
    const double scale = 1.0 + o.mass_error * u(rng);
    m->body_mass[b] *= scale;
    for (int i = 0; i < 3; ++i) m->body_inertia[3 * b + i] *= scale;
    for (int i = 0; i < 3; ++i) m->body_ipos[3 * b + i] += o.com_error_m * u(rng);
  }
  if (o.payload_kg > 0.0) {
    // A point mass at the flange, merged into the last link's inertia exactly.
    const int b = nominal.linkBody(nominal.dof());
    const double m0 = m->body_mass[b], mp = o.payload_kg, mt = m0 + mp;
    const Vec3 c0(m->body_ipos + 3 * b), cp = nominal.flangeInLastLink();
    const Vec3 c = (m0 * c0 + mp * cp) / mt;
    const Eigen::Quaterniond q0(m->body_iquat[4 * b], m->body_iquat[4 * b + 1],
                                m->body_iquat[4 * b + 2], m->body_iquat[4 * b + 3]);
    const Eigen::Matrix3d R0 = q0.toRotationMatrix();
    const Eigen::Matrix3d I0 = R0 * Vec3(m->body_inertia + 3 * b).asDiagonal() * R0.transpose();
    auto shift = [](double mass, const Vec3& d) {
      return mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    };
    const Eigen::Matrix3d I = I0 + shift(m0, c0 - c) + shift(mp, cp - c);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
    Eigen::Matrix3d V = eig.eigenvectors();
    if (V.determinant() < 0) V.col(0) *= -1.0;
    const Eigen::Quaterniond q(V);
    m->body_mass[b] = mt;
    for (int i = 0; i < 3; ++i) {
      m->body_ipos[3 * b + i] = c[i];
      m->body_inertia[3 * b + i] = eig.eigenvalues()[i];
    }
    m->body_iquat[4 * b] = q.w();
    m->body_iquat[4 * b + 1] = q.x();
    m->body_iquat[4 * b + 2] = q.y();
    m->body_iquat[4 * b + 3] = q.z();
  }
}

}  // namespace simulation
}  // namespace proprio
