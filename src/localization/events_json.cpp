#include "proprio/localization/events_json.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace proprio {
using nlohmann::json;

std::string eventToJson(const Event& e, int dof, const std::string& method,
                        const std::string& estimator, double continuous_after_s, double t_now,
                        const ContactEstimate* estimate, const EventClasses* classes) {
  json j;
  j["t_start"] = e.t_start;
  j["t_end"] = e.ongoing() ? json(nullptr) : json(e.t_end);
  j["link"] = e.link > 0 ? json(e.link) : json(nullptr);
  j["point"] = nullptr;
  j["force"] = nullptr;
  j["s"] = nullptr;
  j["hardness"] = nullptr;
  j["motion"] = nullptr;
  j["intent"] = nullptr;
  if (classes) {
    if (classes->hardness) j["hardness"] = classes->hardness;
    if (classes->hardness && classes->hardness_from) j["hardness_from"] = classes->hardness_from;
    if (classes->motion) j["motion"] = classes->motion;
    if (classes->intent) j["intent"] = classes->intent;
  }
  // An ongoing event is "continuous" once it has lasted long enough; "single" is only final.
  const double d = e.duration(t_now);
  if (d > continuous_after_s)
    j["duration"] = "continuous";
  else
    j["duration"] = e.ongoing() ? json(nullptr) : json("single");
  j["method"] = method;
  if (estimate && estimate->valid) {
    auto vec = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
    j["link"] = estimate->link;
    j["point"] = vec(estimate->point);
    j["force"] = vec(estimate->force);
    j["s"] = estimate->s;
    j["residual"] = estimate->residual;
    // The spread of the points that fit on the link (the surface method's posterior).
    if (std::isfinite(estimate->point_sd_m)) j["point_sd"] = estimate->point_sd_m;
    // When the point and force hold (the arm moves during a contact).
    if (std::isfinite(estimate->t)) j["t_peak"] = estimate->t;
    // How fast its torque rose, 10-90 %, the estimator's lag removed (rise.h).
    if (std::isfinite(estimate->rise_s)) j["rise_s"] = estimate->rise_s;
    j["ambiguous"] = estimate->ambiguous;
    json alts = json::array();
    for (const auto& a : estimate->alternatives)
      alts.push_back({{"link", a.link}, {"point", vec(a.point)}, {"residual", a.residual}});
    j["alternatives"] = alts;
    double total = 0.0;
    for (int k = 0; k < dof && k < kMaxDof; ++k)
      total += estimate->link_probability[static_cast<size_t>(k)];
    if (total > 0.0) {
      json probabilities = json::array();
      for (int k = 0; k < dof && k < kMaxDof; ++k)
        probabilities.push_back(estimate->link_probability[static_cast<size_t>(k)]);
      j["link_probabilities"] = probabilities;
      // The smallest set of links holding the method's calibrated mass of the probability.
      std::array<int, kMaxDof> set{};
      const int size = linkSet(*estimate, dof, set);
      json links = json::array();
      for (int i = 0; i < size; ++i) links.push_back(set[static_cast<size_t>(i)]);
      j["link_set"] = links;
    }
    // The point in its link's frame (for a TF), where the method gives it.
    if (estimate->point_link.allFinite()) j["point_link"] = vec(estimate->point_link);
    // Several contacts (../shared/DATASET.md §4): each one, the event's own fields its largest.
    if (estimate->n_contacts >= 2) {
      auto or_null = [&](const Eigen::Vector3d& v) {
        return v.allFinite() ? vec(v) : json(nullptr);
      };
      auto time = [](double t) { return std::isfinite(t) ? json(t) : json(nullptr); };
      json contacts = json::array();
      for (int k = 0; k < estimate->n_contacts && k < kMaxContacts; ++k) {
        const ContactPart& c = estimate->contacts[static_cast<size_t>(k)];
        json part = {{"id", c.id},
                     {"link", c.link > 0 ? json(c.link) : json(nullptr)},
                     {"point", or_null(c.point)},
                     {"force", or_null(c.force)},
                     {"t_start", time(c.t_start)},
                     {"t_end", j["t_end"]},
                     {"t_peak", time(c.t_peak)}};
        if (c.point_link.allFinite()) part["point_link"] = vec(c.point_link);
        if (std::isfinite(c.point_sd_m)) part["point_sd"] = c.point_sd_m;
        contacts.push_back(part);
      }
      j["contacts"] = contacts;
      j["separable"] = estimate->separable;
    }
  }
  // Extensions (documented in docs/guide/formats.md).
  j["id"] = e.id;
  j["t_detect"] = e.t_detect;
  j["estimator"] = estimator;
  json peak = json::array();
  for (int k = 0; k < dof; ++k) peak.push_back(e.peak_tau_ext[k]);
  j["peak_tau_ext"] = peak;
  j["peak_ratio"] = e.peak_ratio;
  if (e.two_levels) {  // the contact / collision levels (DetectorOptions::collision_ratio)
    j["level"] = e.collision ? "collision" : "contact";
    j["t_collision"] = e.collision ? json(e.t_collision) : json(nullptr);
  }
  return j.dump(-1, ' ', false, json::error_handler_t::replace);  // bad UTF-8 from a file: U+FFFD
}

EventClasses riseClasses(const ContactEstimate* estimate, const RiseOptions& rise) {
  const bool measured = estimate && estimate->valid && std::isfinite(estimate->rise_s);
  return withRiseHardness({}, measured ? estimate->rise_s : std::nan(""), rise);
}

}  // namespace proprio
