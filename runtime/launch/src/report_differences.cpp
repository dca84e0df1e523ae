// The difference between the two points of an experiment (a plan as written and the same plan
// with other weights, say): measured, with a 99 % interval, against the predicted difference.
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <tuple>

#include "report_parts.hpp"
#include "tasknet/runs/statistics.hpp"

namespace tasknet::runtime {

using nlohmann::json;

namespace {

constexpr double kZ99 = 2.5758293035489004;  // the normal quantile of a two-sided 99 %

struct Difference {
  std::string measure;
  double measured = 0, lo = 0, hi = 0;
  std::optional<double> handwritten, identified;
};

Difference difference(const std::string& measure, const json& a, const json& b) {
  Difference d;
  d.measure = measure;
  const std::uint64_t ka = a.value("count", std::uint64_t{0}), na = a.value("n", std::uint64_t{0});
  const std::uint64_t kb = b.value("count", std::uint64_t{0}), nb = b.value("n", std::uint64_t{0});
  d.measured = static_cast<double>(kb) / nb - static_cast<double>(ka) / na;
  std::tie(d.lo, d.hi) = newcombe_interval(ka, na, kb, nb, kZ99);
  for (const auto& [key, out] :
       {std::pair{"prediction", &d.handwritten}, std::pair{"identified_prediction", &d.identified}})
    if (a.contains(key) && b.contains(key)) *out = b[key].get<double>() - a[key].get<double>();
  return d;
}

std::vector<Difference> differences(const json& results) {
  std::vector<Difference> out;
  const json& points = results["points"];
  if (!points.is_array() || points.size() != 2) return out;
  // A point that stopped before its end measured something else than the plan: no difference.
  if (!points[0].value("complete", false) || !points[1].value("complete", false)) return out;
  const json& a = object_at(points[0], "measures");
  const json& b = object_at(points[1], "measures");
  for (const auto& [name, m] : a.items())
    if (b.contains(name) && m.value("n", 0) > 0 && b[name].value("n", 0) > 0)
      out.push_back(difference(name, m, b[name]));
  return out;
}

std::string verdict(const Difference& d, const std::optional<double>& predicted) {
  std::string v = d.lo > 0 || d.hi < 0 ? "excludes 0" : "contains 0";
  if (predicted)
    v += *predicted >= d.lo && *predicted <= d.hi ? ", contains the prediction"
                                                  : ", misses the prediction";
  return v;
}

// A predicted difference of two equal values may come out as -1e-16: shown as 0.
std::string fmt_difference(double v) {
  return fmt(std::abs(v) < 5e-4 ? 0.0 : v);
}

std::string point_name(const json& p) {
  return p.value("id", std::string("point"));
}

}  // namespace

std::string differences_markdown(const json& results) {
  const std::vector<Difference> ds = differences(results);
  if (ds.empty()) return {};
  const json& points = results["points"];
  std::ostringstream md;
  md << "\nDifference " << point_name(points[1]) << " − " << point_name(points[0])
     << " (measured, with Newcombe's 99 % interval, against the predicted difference):\n\n"
     << "| measure | measured | 99 % interval | hand-written | verdict | identified | verdict "
        "|\n|---|---|---|---|---|---|---|\n";
  for (const Difference& d : ds)
    md << "| " << d.measure << " | " << fmt_difference(d.measured) << " | [" << fmt(d.lo) << ", "
       << fmt(d.hi) << "] | " << (d.handwritten ? fmt_difference(*d.handwritten) : "—") << " | "
       << verdict(d, d.handwritten) << " | " << (d.identified ? fmt_difference(*d.identified) : "—")
       << " | " << (d.identified ? verdict(d, d.identified) : "—") << " |\n";
  return md.str();
}

std::string differences_html(const json& results) {
  const std::vector<Difference> ds = differences(results);
  if (ds.empty()) return {};
  const json& points = results["points"];
  std::ostringstream h;
  h << "<h2 id='differences'>Difference between the points</h2><p>" << esc(point_name(points[1]))
    << " − " << esc(point_name(points[0]))
    << ": measured, with Newcombe's 99 % interval (from the two Wilson intervals), against the "
       "predicted difference.</p><table><tr><th>measure</th><th>measured</th><th>99 % "
       "interval</th><th>hand-written</th><th>verdict</th><th>identified</th><th>verdict</th></tr>";
  for (const Difference& d : ds)
    h << "<tr><td>" << esc(d.measure) << "</td><td>" << fmt_difference(d.measured) << "</td><td>["
      << fmt(d.lo) << ", " << fmt(d.hi) << "]</td><td>"
      << (d.handwritten ? fmt_difference(*d.handwritten) : "—") << "</td><td>"
      << esc(verdict(d, d.handwritten)) << "</td><td>"
      << (d.identified ? fmt_difference(*d.identified) : "—") << "</td><td>"
      << (d.identified ? esc(verdict(d, d.identified)) : "—") << "</td></tr>";
  h << "</table>";
  return h.str();
}

}  // namespace tasknet::runtime
