#include "juggler/episodes/stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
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

double start_distance_m(const Episode& e) {
  for (const auto& [key, value] : e.sets) {
    if (key != "sim.ball.start_position") continue;
    std::string text = value;
    for (char& c : text) c = (c == '[' || c == ']' || c == ',') ? ' ' : c;
    std::istringstream in(text);
    double x = 0.0, y = 0.0;
    if (in >> x >> y) return std::hypot(x, y);
  }
  return std::nan("");
}

namespace {

// "k of n = p % (Wilson 95 % interval lo-hi %)"
std::string rate_text(std::uint64_t k, std::uint64_t n) {
  double lo = 0.0, hi = 0.0;
  wilson_interval(k, n, 1.96, lo, hi);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%llu of %llu = %.1f %% (Wilson 95 %% interval %.1f-%.1f %%)",
                static_cast<unsigned long long>(k), static_cast<unsigned long long>(n),
                n == 0 ? 0.0 : 100.0 * static_cast<double>(k) / static_cast<double>(n), 100.0 * lo,
                100.0 * hi);
  return buf;
}

// The success by the start's distance from the base axis, against the paddle's reach.
std::string reach_section_md(const std::vector<EpisodeResult>& rows, const ReachBands& reach) {
  struct Band {
    const char* name;
    double lo, hi;
    std::uint64_t n = 0, ok = 0, unreachable = 0;
  };
  Band bands[] = {{"inside the paddle centre's reach", 0.0, reach.centre_m},
                  {"beyond it, within the rim's", reach.centre_m, reach.rim_m},
                  {"beyond the rim's reach", reach.rim_m, INFINITY}};
  for (const EpisodeResult& r : rows) {
    const double d = start_distance_m(r.episode);
    if (!std::isfinite(d)) return "";  // a campaign that does not draw its starts
    for (Band& b : bands) {
      if (d < b.lo || d >= b.hi) continue;
      ++b.n;
      b.ok += r.success ? 1 : 0;
      b.unreachable += r.end_reason == "unreachable" ? 1 : 0;
    }
  }
  std::string out =
      "\n## By the start's distance from the base axis\n\nThe paddle's reach from the robot "
      "model at its home height: centre " +
      fmt(reach.centre_m) + " m, rim " + fmt(reach.rim_m) +
      " m (a start at rest lands below itself).\n\n| start's horizontal distance from the base "
      "axis | episodes | juggling | unreachable |\n| --- | --- | --- | --- |\n";
  for (const Band& b : bands) {
    const std::string range =
        fmt(b.lo) + (std::isfinite(b.hi) ? "-" + fmt(b.hi) + " m" : " m and over");
    out += std::string("| ") + b.name + ": " + range + " | " + std::to_string(b.n) + " | " +
           (b.n > b.unreachable ? rate_text(b.ok, b.n - b.unreachable) : "-") + " | " +
           std::to_string(b.unreachable) + " |\n";
  }
  out += "\nSuccess over the starts inside the centre's reach: " +
         rate_text(bands[0].ok, bands[0].n - bands[0].unreachable) + ".\n";
  return out;
}

}  // namespace

std::string campaign_summary_md(const std::string& name, double target_apex_m,
                                const std::vector<EpisodeResult>& rows, const ReachBands& reach) {
  std::uint64_t ok = 0, unreachable = 0;
  std::map<std::string, std::uint64_t> reasons;
  std::vector<double> end_fail, hits, lateral, apex_err;
  for (const EpisodeResult& r : rows) {
    if (r.success) ++ok;
    if (r.end_reason == "unreachable") ++unreachable;
    ++reasons[r.end_reason];
    if (!r.success && r.end_reason != "unreachable") end_fail.push_back(r.time_to_end_s);
    hits.push_back(static_cast<double>(r.hits));
    if (std::isfinite(r.lateral_rms_m)) lateral.push_back(r.lateral_rms_m);
    if (std::isfinite(r.apex_error_m)) apex_err.push_back(r.apex_error_m);
  }
  for (auto* v : {&end_fail, &hits, &lateral, &apex_err}) std::sort(v->begin(), v->end());
  std::string out = "# Campaign " + name + "\n\n";
  out += "Success (juggling to the end): " + rate_text(ok, rows.size() - unreachable);
  if (unreachable > 0) {
    out += ", over the " + std::to_string(rows.size() - unreachable) + " of " +
           std::to_string(rows.size()) + " episodes not refused as unreachable (" +
           std::to_string(unreachable) +
           " predicted to land beyond the paddle rim's reach: not juggled at, not the law's "
           "failures); over all " +
           rate_text(ok, rows.size());
  }
  out += "\n\n";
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
  for (const EpisodeResult& r : rows) {
    if (r.end_reason != "unreachable") worst.push_back(&r);  // the law's worst
  }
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
  if (reach.centre_m > 0.0) out += reach_section_md(rows, reach);
  return out;
}

}  // namespace juggler::episodes
