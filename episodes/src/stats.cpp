#include "juggler/episodes/stats.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "juggler/episodes/fmt.hpp"

namespace juggler::episodes {
void wilson_interval(std::uint64_t k, std::uint64_t n, double z, double& lo, double& hi) {
  if (n == 0) {
    lo = 0.0;
    hi = 1.0;
    return;
  }
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double centre = (p + z2 / (2.0 * nn)) / (1.0 + z2 / nn);
  const double half = z / (1.0 + z2 / nn) * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  lo = std::max(0.0, centre - half);
  hi = std::min(1.0, centre + half);
}

double percentile_sorted(const std::vector<double>& v, double p) {
  if (v.empty()) return std::nan("");
  const double rank = std::ceil(p * static_cast<double>(v.size()));
  const auto k = static_cast<std::size_t>(std::max(1.0, rank)) - 1;
  return v[std::min(k, v.size() - 1)];
}

std::string campaign_summary_md(const std::string& name, double target_apex_m,
                                const std::vector<EpisodeResult>& rows) {
  std::uint64_t ok = 0;
  std::map<std::string, std::uint64_t> reasons;
  std::vector<double> end_fail, hits, lateral, apex_err;
  for (const EpisodeResult& r : rows) {
    if (r.success) ++ok;
    ++reasons[r.end_reason];
    if (!r.success) end_fail.push_back(r.time_to_end_s);
    hits.push_back(static_cast<double>(r.hits));
    if (std::isfinite(r.lateral_rms_m)) lateral.push_back(r.lateral_rms_m);
    if (std::isfinite(r.apex_error_m)) apex_err.push_back(r.apex_error_m);
  }
  for (auto* v : {&end_fail, &hits, &lateral, &apex_err}) std::sort(v->begin(), v->end());
  double lo = 0.0, hi = 0.0;
  wilson_interval(ok, rows.size(), 1.96, lo, hi);
  std::string out = "# Campaign " + name + "\n\n";
  char buf[256];
  std::snprintf(
      buf, sizeof buf,
      "Success (juggling to the end): %llu of %zu = %.1f %% (Wilson 95 %% interval %.1f-%.1f "
      "%%)\n\n",
      static_cast<unsigned long long>(ok), rows.size(),
      rows.empty() ? 0.0 : 100.0 * static_cast<double>(ok) / static_cast<double>(rows.size()),
      100.0 * lo, 100.0 * hi);
  out += buf;
  out += "End reasons:";
  for (const auto& [reason, n] : reasons) out += " " + reason + " " + std::to_string(n) + ";";
  out +=
      "\n\n| figure | n | p5 | p25 | p50 | p75 | p95 | max |\n| --- | --- | --- | --- | --- | --- "
      "| --- | --- |\n";
  auto line = [&](const char* label, const std::vector<double>& v) {
    out += std::string("| ") + label + " | " + std::to_string(v.size());
    for (double p : {0.05, 0.25, 0.5, 0.75, 0.95, 1.0}) out += " | " + fmt(percentile_sorted(v, p));
    out += " |\n";
  };
  line("time to end, failed episodes (s)", end_fail);
  line("hits", hits);
  line("lateral RMS at hits after 10 s (m)", lateral);
  line(("apex error: distance of the mean apex from " + fmt(target_apex_m) + " m (m)").c_str(),
       apex_err);

  std::vector<const EpisodeResult*> worst;
  for (const EpisodeResult& r : rows) worst.push_back(&r);
  std::sort(worst.begin(), worst.end(), [](const EpisodeResult* a, const EpisodeResult* b) {
    if (a->success != b->success) return !a->success;
    if (a->time_to_end_s != b->time_to_end_s) return a->time_to_end_s < b->time_to_end_s;
    if (a->lateral_rms_m != b->lateral_rms_m) return a->lateral_rms_m > b->lateral_rms_m;
    return a->episode.index < b->episode.index;
  });
  worst.resize(std::min<std::size_t>(worst.size(), 5));
  out +=
      "\n## Worst episodes\n\n| episode | end | at (s) | hits | lateral RMS (m) | parameters |\n| "
      "--- | --- | --- | --- | --- | --- |\n";
  for (const EpisodeResult* r : worst) {
    std::string params;
    for (const auto& [k, v] : r->episode.sets) params += (params.empty() ? "" : ", ") + k + "=" + v;
    out += "| " + std::to_string(r->episode.index) + " | " + r->end_reason + " | " +
           fmt(r->time_to_end_s) + " | " + std::to_string(r->hits) + " | " + fmt(r->lateral_rms_m) +
           " | " + params + " |\n";
  }
  out += "\nReplay any one alone:\n\n```sh\n";
  for (const EpisodeResult* r : worst) out += r->command + "\n";
  out += "```\n";
  return out;
}

}  // namespace juggler::episodes
