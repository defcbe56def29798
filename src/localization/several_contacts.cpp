// Several contacts (several_contacts.h): a change point in the single-contact tracker's χ²
// growth, then a second tracker with the first contact projected out, then both forces jointly
// at every sample.
#include "proprio/localization/several_contacts.h"

#include <Eigen/SVD>

#include "proprio/core/error.h"
#include "surface_impl.h"

namespace proprio {

namespace {

using Mat3 = Eigen::Matrix3d;
using StackedMatrix = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::ColMajor, kMaxDof, 6>;

void requireFinite(const char* field, double v, double min) {
  if (!(std::isfinite(v) && v >= min))
    throw Error(std::string("several contacts: ") + field +
                " must be finite and >= " + std::to_string(min) + ", got " + std::to_string(v));
}

}  // namespace

bool separableContacts(Dynamics& dyn, int link1, const Eigen::Vector3d& point1, int link2,
                       const Eigen::Vector3d& point2, int* rank) {
  const int seen = std::max(link1, link2);
  if (rank) *rank = 0;
  if (link1 < 1 || link2 < 1 || link1 == link2 || seen > dyn.model().dof()) return false;
  PointJacobian J1, J2;
  dyn.pointJacobianWorld(link1, point1, J1);
  dyn.pointJacobianWorld(link2, point2, J2);
  StackedMatrix G(seen, 6);
  G.leftCols<3>() = J1.transpose().topRows(seen);
  G.rightCols<3>() = J2.transpose().topRows(seen);
  const Eigen::JacobiSVD<StackedMatrix> svd(G);
  const auto& sv = svd.singularValues();
  int r = 0;
  while (r < sv.size() && sv(r) > 1e-6 * sv(0)) ++r;
  if (rank) *rank = r;
  return seen > r;
}

void checkOptions(const SeveralContactsOptions& o) {
  requireFinite("max_contacts", o.max_contacts, 1.0);
  if (o.max_contacts > kMaxContacts)
    throw Error("several contacts: max_contacts must be <= " + std::to_string(kMaxContacts) +
                ", got " + std::to_string(o.max_contacts));
  requireFinite("max_chi2_rate", o.max_chi2_rate, 0.0);
  requireFinite("min_blocks", o.min_blocks, 1.0);
  requireFinite("occam_nats", o.occam_nats, 0.0);
}

// The second tracker's settings: the first's with the two-contact link choice.
ContactTrackerOptions secondTracker(ContactTrackerOptions o, const SeveralContactsOptions& so) {
  o.occam_nats = so.occam_nats;
  return o;
}

struct SeveralContacts::Impl {
  ContactTracker first, second;
  SeveralContactsOptions o;
  Dynamics dyn;
  Skeleton skel;
  int dof;
  JointVector inv_noise;  // 1 / σ per joint, floored as the trackers floor it
  double floor_nm, lambda, block_s;
  double rate = 1000.0;
  std::vector<double> t;
  std::vector<JointVector> q, tau;
  SeveralContactsTest test;
  size_t change = 0;  // the change point's sample
  PointJacobian J1, J2;

  Impl(const RobotModel& model, const ContactTrackerOptions& to, const SeveralContactsOptions& so)
      : first(model, to),
        second(model, secondTracker(to, so)),
        o(so),
        dyn(model),
        skel(model),
        dof(model.dof()) {
    checkOptions(so);
    floor_nm = std::max(to.min_joint_noise_nm, 1e-3);
    inv_noise = JointVector::Constant(dof, 1.0 / floor_nm);
    lambda = to.force_scale_n > 0.0 ? 1.0 / (to.force_scale_n * to.force_scale_n) : 0.0;
    block_s = to.block_s;
    // A contact's samples: their buffers keep their capacity from one contact to the next.
    constexpr size_t kReserve = 1 << 14;
    t.reserve(kReserve);
    q.reserve(kReserve);
    tau.reserve(kReserve);
  }

  // The change point of the tracker's χ² growth: the split of its blocks into two rates that
  // gains the most likelihood over one rate (χ² scaled by an unknown factor on each side).
  void changePoint(size_t block_samples) {
    test = {};
    change = 0;
    const size_t nb = first.historySize();
    const auto min_b = static_cast<size_t>(o.min_blocks);
    if (nb < 2 * min_b) return;
    const double c_total = first.history(nb - 1).cost_min;
    double e_total = 0.0;
    for (size_t b = 0; b < nb; ++b) e_total += first.history(b).dof;
    auto rate = [](double c, double e) { return std::max(c / std::max(e, 1e-12), 1e-12); };
    const double r_all = rate(c_total, e_total);
    double e_before = 0.0;
    for (size_t b = 0; b < nb; ++b) {
      e_before += first.history(b).dof;
      const size_t split = b + 1;  // the first block after the change
      if (split < min_b || nb - split < min_b) continue;
      const double c_before = first.history(b).cost_min;
      const double r0 = rate(c_before, e_before), r1 = rate(c_total - c_before, e_total - e_before);
      const double lr = 0.5 * (e_total * std::log(r_all) - e_before * std::log(r0) -
                               (e_total - e_before) * std::log(r1));
      if (r1 > r0 && lr > test.log_ratio) {
        test.log_ratio = lr;
        test.rate_before = r0;
        test.rate_after = r1;
        change = std::min(split * block_samples, t.size() - 1);
        test.t_change = t[change];
      }
    }
    test.several = o.max_contacts >= 2 && test.rate_after > o.max_chi2_rate;
  }

  // Both forces at a sample (contact 2 only when `both`; whitened, the force prior's ridge).
  void forcesAt(const JointVector& q, const JointVector& tau, int l1, const Vec3& p1_L, int l2,
                const Vec3& p2_L, bool both, Vec3& F1, Vec3& F2) {
    dyn.updateKinematics(q);
    dyn.pointJacobianWorld(l1, dyn.linkPosition(l1) + dyn.linkRotation(l1) * p1_L, J1);
    const JointVector y = inv_noise.cwiseProduct(tau);
    F2.setZero();
    if (!both) {
      const PointJacobian Jd = J1 * inv_noise.asDiagonal();
      const Mat3 H = Jd * Jd.transpose() + (lambda + 1e-12) * Mat3::Identity();
      F1 = H.inverse() * (Jd * y);
      return;
    }
    dyn.pointJacobianWorld(l2, dyn.linkPosition(l2) + dyn.linkRotation(l2) * p2_L, J2);
    StackedMatrix G(dof, 6);
    G.leftCols<3>() = inv_noise.asDiagonal() * J1.transpose();
    G.rightCols<3>() = inv_noise.asDiagonal() * J2.transpose();
    Eigen::Matrix<double, 6, 6> H = G.transpose() * G;
    H.diagonal().array() += lambda + 1e-12;
    const Eigen::Matrix<double, 6, 1> F = H.ldlt().solve(G.transpose() * y);
    F1 = F.head<3>();
    F2 = F.tail<3>();
  }

  void run(ContactTracker& tracker, size_t from, size_t to) {
    tracker.start(rate);
    for (size_t i = from; i < to; ++i) tracker.update(q[i], tau[i]);
    tracker.flush();
  }

  ContactEstimate estimate(double t_peak, const JointVector& tau_peak);
};

ContactEstimate SeveralContacts::Impl::estimate(double t_peak, const JointVector& tau_peak) {
  const size_t n = t.size();
  test = {};
  if (n == 0) return {};
  const size_t peak = std::min<size_t>(
      n - 1, static_cast<size_t>(std::lower_bound(t.begin(), t.end(), t_peak) - t.begin()));
  first.flush();
  ContactEstimate single = first.estimate(q[peak], tau_peak);
  if (!single.valid) return single;
  const auto block_samples = static_cast<size_t>(std::max(1L, std::lround(block_s * rate)));
  changePoint(block_samples);
  const size_t split = change;
  if (!test.several || split == 0) return single;
  // The first contact as it stood before the second began; the second with it projected out
  // (both by the second tracker, whose link choice is the two-contact one).
  second.setKnownContact(0, Vec3::Zero());
  run(second, 0, split);
  const ContactEstimate one = second.estimate(q[split - 1], tau[split - 1]);
  second.setKnownContact(one.link, one.point_link);
  run(second, split, n);
  const ContactEstimate two = second.estimate(q[n - 1], tau[n - 1]);
  if (!one.valid || !two.valid) return single;
  // Each contact's force at every sample; its peak is where its force is largest.
  size_t peak1 = 0, peak2 = split;
  double f1_max = -1.0, f2_max = -1.0;
  Vec3 F1, F2;
  for (size_t i = 0; i < n; ++i) {
    forcesAt(q[i], tau[i], one.link, one.point_link, two.link, two.point_link, i >= split, F1, F2);
    if (F1.norm() > f1_max) f1_max = F1.norm(), peak1 = i;
    if (i >= split && F2.norm() > f2_max) f2_max = F2.norm(), peak2 = i;
  }
  ContactEstimate est = single;
  est.n_contacts = 2;
  dyn.updateKinematics(q[peak2]);
  const Vec3 p1 = dyn.linkPosition(one.link) + dyn.linkRotation(one.link) * one.point_link;
  const Vec3 p2 = dyn.linkPosition(two.link) + dyn.linkRotation(two.link) * two.point_link;
  est.separable = separableContacts(dyn, one.link, p1, two.link, p2, &test.rank);
  const std::array<const ContactEstimate*, 2> parts{&one, &two};
  const std::array<size_t, 2> starts{0, split}, peaks{peak1, peak2};
  for (size_t k = 0; k < 2; ++k) {
    ContactPart& c = est.contacts[k];
    c.id = static_cast<int>(k) + 1;
    c.link = parts[k]->link;
    c.t_start = t[starts[k]];
    c.t_peak = t[peaks[k]];
    if (!est.separable) continue;
    forcesAt(q[peaks[k]], tau[peaks[k]], one.link, one.point_link, two.link, two.point_link,
             peaks[k] >= split, F1, F2);
    c.point_link = parts[k]->point_link;
    c.point = dyn.linkPosition(c.link) + dyn.linkRotation(c.link) * c.point_link;
    c.force = k == 0 ? F1 : F2;
    c.point_sd_m = parts[k]->point_sd_m;
  }
  if (!est.separable) return est;
  // The estimate's own fields: the contact with the larger force at the peak.
  forcesAt(q[peak], tau[peak], one.link, one.point_link, two.link, two.point_link, peak >= split,
           F1, F2);
  const size_t main = F2.norm() > F1.norm() ? 1 : 0;
  const ContactEstimate& m = *parts[main];
  est.link = m.link;
  est.point_link = m.point_link;
  est.point = dyn.linkPosition(m.link) + dyn.linkRotation(m.link) * m.point_link;
  est.s = skel.sOfPoint(dyn, m.link, est.point);
  est.force = main == 1 ? F2 : F1;
  est.link_probability = m.link_probability;
  est.point_sd_m = m.point_sd_m;
  est.ambiguous = m.ambiguous;
  est.alternatives = m.alternatives;
  return est;
}

SeveralContacts::SeveralContacts(const RobotModel& model, const ContactTrackerOptions& tracker,
                                 const SeveralContactsOptions& options)
    : impl_(std::make_unique<Impl>(model, tracker, options)) {}

SeveralContacts::~SeveralContacts() = default;

bool SeveralContacts::setJointNoise(const JointVector& sigma_nm) {
  Impl& m = *impl_;
  if (!m.first.setJointNoise(sigma_nm) || !m.second.setJointNoise(sigma_nm)) return false;
  m.inv_noise = sigma_nm.cwiseMax(m.floor_nm).cwiseInverse();
  return true;
}

void SeveralContacts::start(double rate_hz) {
  Impl& m = *impl_;
  m.rate = std::isfinite(rate_hz) && rate_hz > 0.0 ? rate_hz : 1000.0;
  m.t.clear();
  m.q.clear();
  m.tau.clear();
  m.first.start(m.rate);
}

bool SeveralContacts::update(double t, const JointVector& q, const JointVector& tau) {
  Impl& m = *impl_;
  if (!std::isfinite(t) || !m.first.update(q, tau)) return false;
  m.t.push_back(t);
  m.q.push_back(q);
  m.tau.push_back(tau);
  return true;
}

ContactEstimate SeveralContacts::estimate(double t_peak, const JointVector& tau_peak) {
  const auto t0 = Clock::now();
  ContactEstimate est = impl_->estimate(t_peak, tau_peak);
  est.us = microsSince(t0);  // every pass over the contact included
  return est;
}

ContactEstimate SeveralContacts::causalEstimate(const JointVector& q, const JointVector& tau) {
  return impl_->first.estimate(q, tau);
}

const SeveralContactsTest& SeveralContacts::lastTest() const { return impl_->test; }

}  // namespace proprio
