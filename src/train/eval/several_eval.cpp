// One event's several-contacts figures (several_eval.h).
#include "train/eval/several_eval.h"

#include <algorithm>

namespace proprio::eval {

namespace {

// The labelled contact of id `id` at a truth sample (the main columns' or a further one's).
const ContactLabel* labelOf(const TruthSample& t, int id, ContactLabel& main) {
  main = {t.link, t.contact_id, t.point, t.force};
  if (t.contact && t.has_point && t.contact_id == id) return &main;
  for (const ContactLabel& c : t.further)
    if (c.id == id) return &c;
  return nullptr;
}

}  // namespace

void scoreSeveral(LocalizationRun& run, const RobotModel& model, const Recording& rec, size_t first,
                  size_t last, const ContactEstimate& est, const JointVector& thresholds,
                  Dynamics& dyn) {
  if (!est.valid || !rec.meta.labelled) return;
  last = std::min(last, rec.truth.size());
  std::array<double, kMaxContacts + 1> ratio{};  // per contact id, its largest torque ratio
  std::array<int, kMaxContacts + 1> link_of{};
  bool any = false, overlap = false;
  size_t overlap_sample = 0;
  PointJacobian J;
  auto torque_ratio = [&](const Sample& s, const ContactLabel& c) {
    dyn.updateKinematics(s.q);
    dyn.pointJacobianWorld(c.link, c.point, J);
    return (J.transpose() * c.force).cwiseAbs().cwiseQuotient(thresholds).maxCoeff();
  };
  for (size_t i = first; i < last; ++i) {
    const TruthSample& t = rec.truth[i];
    any = any || t.contact;
    if (t.further.empty() || !t.has_point) continue;
    if (!overlap) overlap_sample = i;
    overlap = true;
    const std::array<ContactLabel, 2> both{ContactLabel{t.link, t.contact_id, t.point, t.force},
                                           t.further.front()};
    for (size_t k = 0; k < 2; ++k) {
      const int id = both[k].id > 0 ? both[k].id : static_cast<int>(k) + 1;
      if (id > kMaxContacts || both[k].link < 1) continue;
      const auto slot = static_cast<size_t>(id);
      if (link_of[slot] == 0) link_of[slot] = both[k].link;
      if (i % 5 == 0) ratio[slot] = std::max(ratio[slot], torque_ratio(rec.samples[i], both[k]));
    }
  }
  const bool reported = est.n_contacts >= 2;
  if (!overlap) {
    if (!any) return;
    ++run.single_truth;
    run.single_reported_several += reported ? 1 : 0;
    return;
  }
  if (!(ratio[1] >= kObservableRatio && ratio[2] >= kObservableRatio)) return;
  ++run.several_truth;
  if (!reported) return;
  ++run.several_reported;
  // Whether the torques can tell the labelled contacts apart, 0.1 s into their overlap.
  size_t at = overlap_sample;
  while (at + 1 < last && !rec.truth[at + 1].further.empty() &&
         rec.samples[at].t < rec.samples[overlap_sample].t + 0.1)
    ++at;
  const TruthSample& ta = rec.truth[at];
  dyn.updateKinematics(rec.samples[at].q);
  const bool separable =
      separableContacts(dyn, ta.link, ta.point, ta.further.front().link, ta.further.front().point);
  run.several_truth_separable += separable;
  run.several_first_right += est.contacts[0].link == link_of[1];
  run.several_second_right += est.contacts[1].link == link_of[2];
  const bool both = est.contacts[0].link == link_of[1] && est.contacts[1].link == link_of[2];
  run.several_links_right += separable ? est.separable && both : !est.separable;
  const size_t links = static_cast<size_t>(model.dof()) + 1;
  if (run.contact_point_err2_by_link.size() < links) run.contact_point_err2_by_link.resize(links);
  for (int k = 0; k < est.n_contacts && k < kMaxContacts; ++k) {
    const ContactPart& c = est.contacts[static_cast<size_t>(k)];
    if (!c.point.allFinite() || !std::isfinite(c.t_peak)) continue;
    const size_t i = std::min(sampleIndexAt(rec.samples, c.t_peak), rec.truth.size() - 1);
    ContactLabel main;
    const ContactLabel* truth = labelOf(rec.truth[i], c.id, main);
    if (!truth || truth->link < 1 || static_cast<size_t>(truth->link) >= links) continue;
    run.contact_point_err2_by_link[static_cast<size_t>(truth->link)].push_back(
        (c.point - truth->point).squaredNorm());
  }
}

}  // namespace proprio::eval
