#include "proprio/core/results.h"

#include <cmath>

#include <nlohmann/json.hpp>

namespace proprio {
using nlohmann::json;

void writeResults(std::ostream& os, const std::vector<ResultRow>& rows) {
  json arr = json::array();
  for (const auto& r : rows) {
    json j = {{"task", r.task}, {"method", r.method}, {"metric", r.metric}};
    j["value"] = std::isfinite(r.value) ? json(r.value) : json(nullptr);
    j["paper"] = r.paper ? json(*r.paper) : json(nullptr);
    if (!r.scenario.empty()) j["scenario"] = r.scenario;
    if (r.n) j["n"] = *r.n;
    if (!r.split.empty()) j["split"] = r.split;
    arr.push_back(j);
  }
  os << json{{"rows", arr}}.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
}

}  // namespace proprio
