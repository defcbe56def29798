// The paper's method: s on the skeleton, φ about the line, a unit force normal to the line
// (DIRECT-L then BOBYQA).
#include <nlopt.hpp>

#include "localization/options.h"
#include "localization/surface_impl.h"
#include "proprio/localization/localization_method.h"

namespace proprio {
const char* toString(LocalizationMethod m) {
  return m == LocalizationMethod::kPaper   ? "paper"
         : m == LocalizationMethod::kEvent ? "event"
         : m == LocalizationMethod::kTrack ? "track"
                                           : "surface";
}
// -------------------------------------------------------------------------------------------
// The paper's method: s on the skeleton, φ about the line, a unit force normal to the line.

struct PaperLocalizer::Impl {
  RobotModel model;  // a copy of the shared handle
  LocalizerOptions o;
  Dynamics dyn;
  Skeleton skel;
  JointVector tau_unit;  // τ_m / ‖τ_m‖
  PointJacobian J;

  Impl(const RobotModel& m, const LocalizerOptions& opt) : model(m), o(opt), dyn(m), skel(m) {
    checkOptions(opt, m.dof());
  }

  // Point, link and unit force direction for (s, p).
  bool candidate(double s, double p, int& link, Vec3& point, Vec3& dir) {
    point = skel.pointOfS(dyn, s, &link);
    if (link < 1) return false;  // the base segment: no joint can feel it
    const Vec3 a = link < model.dof() ? Vec3(dyn.jointOrigin(link + 1) - dyn.jointOrigin(link))
                                      : Vec3(dyn.flange() - dyn.jointOrigin(link));
    const Vec3 axis = a.norm() > 1e-9 ? a.normalized() : dyn.linkRotation(link).col(2);
    Vec3 e1, e2;
    lineFrame(axis, e1, e2);
    const double phi = 2.0 * M_PI * p;
    dir = std::cos(phi) * e1 + std::sin(phi) * e2;
    return true;
  }

  // Eq. 12: ‖τ_m/‖τ_m‖ − τ_s/‖τ_s‖‖ (2, the largest value, where the candidate gives no torque).
  double objective(double s, double p) {
    int link;
    Vec3 point, dir;
    if (!candidate(s, p, link, point, dir)) return 2.0;
    dyn.pointJacobianWorld(link, point, J);
    const JointVector tau_s = J.transpose() * dir;
    const double norm = tau_s.norm();
    if (norm < 1e-9) return 2.0;
    return (tau_unit - tau_s / norm).norm();
  }
};

PaperLocalizer::PaperLocalizer(const RobotModel& model, const LocalizerOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {}
PaperLocalizer::~PaperLocalizer() = default;

ContactEstimate PaperLocalizer::estimate(const JointVector& q, const JointVector& tau_ext) {
  const auto t0 = Clock::now();
  Impl& m = *impl_;
  ContactEstimate e;
  const double tau_norm = tau_ext.norm();
  if (unusable(q, tau_ext, m.model.dof(), m.o)) {
    e.us = microsSince(t0);
    return e;
  }
  m.dyn.updateKinematics(q);
  m.tau_unit = tau_ext / tau_norm;
  auto f = [](const std::vector<double>& x, std::vector<double>&, void* data) {
    return static_cast<Impl*>(data)->objective(x[0], x[1]);
  };
  // Global: DIRECT-L over the unit square.
  nlopt::opt global(nlopt::GN_DIRECT_L, 2);
  global.set_lower_bounds({0.0, 0.0});
  global.set_upper_bounds({1.0, 1.0});
  global.set_min_objective(f, &m);
  global.set_maxeval(m.o.paper.direct_evaluations);
  std::vector<double> x = {0.5, 0.5};
  double best = 2.0;
  try {
    global.optimize(x, best);
  } catch (const std::exception&) {
    // NLopt signals "max evaluations reached" and round-off as exceptions on some versions.
  }
  // Local: BOBYQA in a small box around DIRECT's best.
  nlopt::opt local(nlopt::LN_BOBYQA, 2);
  local.set_lower_bounds({std::max(0.0, x[0] - m.o.paper.local_box), x[1] - m.o.paper.local_box});
  local.set_upper_bounds({std::min(1.0, x[0] + m.o.paper.local_box), x[1] + m.o.paper.local_box});
  local.set_min_objective(f, &m);
  local.set_maxeval(200);
  local.set_xtol_abs(1e-7);
  try {
    double refined = best;
    std::vector<double> y = x;
    local.optimize(y, refined);
    if (refined <= best) {
      x = y;
      best = refined;
    }
  } catch (const std::exception&) {
  }
  int link;
  Vec3 point, dir;
  if (!m.candidate(x[0], x[1], link, point, dir)) {
    e.us = microsSince(t0);
    return e;
  }
  m.dyn.pointJacobianWorld(link, point, m.J);
  const JointVector tau_s = m.J.transpose() * dir;
  // Eq. 11: the magnitude from the ratio of norms.
  const double magnitude = tau_s.norm() > 1e-9 ? tau_norm / tau_s.norm() : 0.0;
  e.valid = true;
  e.link = link;
  e.point = point;
  e.force = magnitude * dir;
  e.s = x[0];
  e.objective = best;
  e.residual = (tau_ext - magnitude * tau_s).norm() / tau_norm;
  e.us = microsSince(t0);
  return e;
}

}  // namespace proprio
