// tasknet report: one self-contained HTML page (inline SVG, no scripts, no network) and a
// Markdown summary from results.json.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "tasknet/analysis/diagnostic.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/runtime/launch.hpp"

namespace tasknet::runtime {

namespace fs = std::filesystem;
using analysis::InputError;
using nlohmann::json;

namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string fmt(double v, int digits = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

struct Row {
  std::string point, label, measure;
  std::optional<double> prediction;
  std::uint64_t count = 0, n = 0;
  double proportion = 0, lo = 0, hi = 1;
  std::optional<bool> inside;
};

std::vector<Row> rows_of(const json& results) {
  std::vector<Row> rows;
  for (const json& p : results["points"]) {
    for (const auto& [name, m] : object_at(p, "measures").items()) {
      Row r;
      r.point = p.value("id", "point-0");
      r.label = p.value("label", "");
      if (r.label.empty())
        for (const auto& [k, v] : object_at(p, "parameters").items())
          r.label += (r.label.empty() ? "" : ", ") + k + "=" + v.get<std::string>();
      if (r.label.empty()) r.label = "(scenario as written)";
      r.measure = name;
      if (m.contains("prediction")) r.prediction = m["prediction"].get<double>();
      r.count = m.value("count", std::uint64_t{0});
      r.n = m.value("n", std::uint64_t{0});
      r.proportion = m.value("proportion", 0.0);
      r.lo = m["interval"][0];
      r.hi = m["interval"][1];
      if (m.contains("inside")) r.inside = m["inside"].get<bool>();
      rows.push_back(r);
    }
  }
  return rows;
}

// Predicted (circles) and measured with their intervals (squares, whiskers) per point.
std::string comparison_svg(const std::vector<Row>& rows, const std::string& measure) {
  std::vector<const Row*> rs;
  for (const Row& r : rows)
    if (r.measure == measure) rs.push_back(&r);
  const int w = 640, h = 300, left = 60, right = 20, top = 20, bottom = 70;
  const double pw = w - left - right, ph = h - top - bottom;
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h << "' role='img' aria-label='"
    << esc(measure) << ": predicted and measured'>";
  s << "<rect x='" << left << "' y='" << top << "' width='" << pw << "' height='" << ph << "' fill='#fafafa' stroke='#ccc'/>";
  for (int i = 0; i <= 4; ++i) {
    const double y = top + ph * (1 - i / 4.0);
    s << "<line x1='" << left << "' x2='" << left + pw << "' y1='" << y << "' y2='" << y << "' stroke='#e3e3e3'/>";
    s << "<text x='" << left - 8 << "' y='" << y + 4 << "' font-size='11' text-anchor='end'>" << fmt(i / 4.0, 2) << "</text>";
  }
  const std::size_t n = rs.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double x = left + pw * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
    auto Y = [&](double v) { return top + ph * (1 - v); };
    const Row& r = *rs[i];
    s << "<line class='interval' x1='" << x + 6 << "' x2='" << x + 6 << "' y1='" << Y(r.lo) << "' y2='" << Y(r.hi)
      << "' stroke='#d9730d' stroke-width='2'/>";
    s << "<rect class='measured' x='" << x + 2 << "' y='" << Y(r.proportion) - 4 << "' width='8' height='8' fill='#d9730d'>"
      << "<title>measured " << fmt(r.proportion) << " (" << r.count << "/" << r.n << ")</title></rect>";
    if (r.prediction)
      s << "<circle class='predicted' cx='" << x - 6 << "' cy='" << Y(*r.prediction) << "' r='5' fill='#2f6fdf'><title>predicted "
        << fmt(*r.prediction) << "</title></circle>";
    s << "<text x='" << x << "' y='" << top + ph + 16 << "' font-size='11' text-anchor='middle'>" << esc(r.label) << "</text>";
  }
  s << "<circle cx='" << left + 10 << "' cy='" << h - 18 << "' r='5' fill='#2f6fdf'/><text x='" << left + 20 << "' y='"
    << h - 14 << "' font-size='12'>predicted (analysis)</text>";
  s << "<rect x='" << left + 170 << "' y='" << h - 22 << "' width='8' height='8' fill='#d9730d'/><text x='" << left + 184
    << "' y='" << h - 14 << "' font-size='12'>measured, with its 95 % Wilson interval</text>";
  s << "</svg>";
  return s.str();
}

// Probabilities over time: one polyline per curve on [0, times[shown − 1]], a legend below.
struct Curve {
  const json* values;
  const char* css_class;
  const char* colour;
  std::string label;
  bool step = false;  // a measured share: flat between the grid's times
};
std::string curves_svg(const json& times, std::size_t shown, const std::vector<Curve>& curves, const std::string& aria,
                       int w, int h) {
  if (shown < 2 || times.size() < shown) return "";
  const int left = 50, right = 15, top = 15, bottom = 40;
  const double pw = w - left - right, ph = h - top - bottom;
  const double tmax = std::max(1e-9, times[shown - 1].get<double>());
  auto X = [&](double v) { return left + pw * v / tmax; };
  auto Y = [&](double v) { return top + ph * (1 - v); };
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h << "' role='img' aria-label='"
    << esc(aria) << "'>";
  s << "<rect x='" << left << "' y='" << top << "' width='" << pw << "' height='" << ph << "' fill='#fafafa' stroke='#ccc'/>";
  for (int i = 0; i <= 2; ++i)
    s << "<text x='" << left - 6 << "' y='" << Y(i / 2.0) + 4 << "' font-size='10' text-anchor='end'>" << fmt(i / 2.0, 1) << "</text>";
  s << "<text x='" << left + pw << "' y='" << h - 22 << "' font-size='10' text-anchor='end'>t = " << fmt(tmax, 1) << " s</text>";
  int legend_x = left + 6;
  for (const Curve& c : curves) {
    const json& v = *c.values;
    s << "<polyline class='" << c.css_class << "' fill='none' stroke='" << c.colour << "' stroke-width='2' points='";
    for (std::size_t i = 0; i < shown && i < v.size(); ++i) {
      if (c.step && i > 0) s << X(times[i]) << "," << Y(v[i - 1]) << " ";
      s << X(times[i]) << "," << Y(v[i]) << " ";
    }
    s << "'/><text x='" << legend_x << "' y='" << h - 8 << "' font-size='11' fill='" << c.colour << "'>" << esc(c.label)
      << "</text>";
    legend_x += 7 * static_cast<int>(c.label.size()) + 16;
  }
  s << "</svg>";
  return s.str();
}

std::string curve_svg(const json& curve, const std::string& label) {
  return curves_svg(curve["times"], curve["times"].size(),
                    {{&curve["predicted"], "predicted-curve", "#2f6fdf", "predicted P(by t)"},
                     {&curve["measured"], "measured-curve", "#d9730d", "measured share of episodes", true}},
                    "curve " + label, 420, 240);
}

// Fig. 7.5a: distinct state changes against all state changes, per action, over the episodes.
std::string coverage_svg(const json& actions) {
  const int w = 460, h = 260, left = 50, right = 130, top = 15, bottom = 40;
  const double pw = w - left - right, ph = h - top - bottom;
  double xmax = 1, ymax = 1;
  for (const json& a : actions)
    for (const json& c : a["coverage"]) {
      xmax = std::max(xmax, c[2].get<double>());
      ymax = std::max(ymax, c[3].get<double>());
    }
  static const char* kColours[] = {"#2f6fdf", "#d9730d", "#17803d", "#8e44ad", "#c62828", "#555555", "#b8860b"};
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h
    << "' role='img' aria-label='coverage'><rect x='" << left << "' y='" << top << "' width='" << pw << "' height='" << ph
    << "' fill='#fafafa' stroke='#ccc'/>";
  s << "<text x='" << left - 6 << "' y='" << top + 8 << "' font-size='10' text-anchor='end'>" << ymax << "</text>"
    << "<text x='" << left + pw << "' y='" << h - 22 << "' font-size='10' text-anchor='end'>" << xmax
    << " changes</text><text x='" << left << "' y='" << h - 22 << "' font-size='10'>0</text>";
  std::size_t i = 0;
  for (const json& a : actions) {
    const char* colour = kColours[i % 7];
    s << "<polyline class='coverage-curve' fill='none' stroke='" << colour << "' stroke-width='2' points='"
      << left << "," << top + ph << " ";
    for (const json& c : a["coverage"])
      s << left + pw * c[2].get<double>() / xmax << "," << top + ph * (1 - c[3].get<double>() / ymax) << " ";
    s << "'/><text x='" << left + pw + 8 << "' y='" << top + 14 + 16 * i << "' font-size='11' fill='" << colour << "'>"
      << esc(a.value("name", "")) << "</text>";
    ++i;
  }
  s << "<text x='" << left << "' y='" << h - 6 << "' font-size='11'>distinct changes (up) against all changes (right)</text></svg>";
  return s.str();
}

// Measured P(by t) against the hand-written and the identified models' predictions.
std::string identification_curve_svg(const json& c) {
  return curves_svg(c["times"], c.value("shown", std::size_t{0}),
                    {{&c["measured_curve"], "measured-curve", "#d9730d", "measured", true},
                     {&c["handwritten"]["curve"], "handwritten-curve", "#888888", "hand-written models"},
                     {&c["identified"]["curve"], "identified-curve", "#2f6fdf", "identified models"}},
                    "identified and hand-written predictions", 560, 280);
}

std::string identification_section(const json& id) {
  std::ostringstream h;
  h << "<h2 id='identification'>Identification (thesis ch. 7)</h2><p>The action models were identified from "
    << id.value("episodes", 0) << " episodes (" << fmt(id.value("seconds", 0.0), 0)
    << " simulated seconds) of the data collection experiment on the ODE field: one action at a time, chosen at random "
       "among those whose running-conditions hold, less-chosen actions more often (§7.1). Every change of the "
    << id["predicates"].size()
    << " identification predicates is an event of the running action; its rate is how often it happened divided by the "
       "time spent in its first state while that action ran (§7.2). The environment's own changes are part of the "
       "action models, as in the thesis.</p>";
  h << "<table id='identified-actions'><tr><th>action</th><th>selected</th><th>state changes</th><th>distinct changes</th>"
       "<th>states</th></tr>";
  for (const json& a : id["actions"])
    h << "<tr><td>" << esc(a.value("name", "")) << "</td><td>" << a.value("selections", 0) << "</td><td>"
      << a.value("fired", 0) << "</td><td>" << a.value("distinct", 0) << "</td><td>" << a.value("states", 0) << "</td></tr>";
  h << "</table><figure>" << coverage_svg(id["actions"])
    << "<figcaption>Coverage (Fig. 7.5a): a curve still rising means changes not seen yet.</figcaption></figure>";
  const json comparisons = id.value("comparisons", json::array());
  if (!comparisons.empty()) {
    const json& first = comparisons[0];
    h << "<h3>Identified against hand-written models</h3><p>Fresh runs of the task (" << first.value("episodes", 0)
      << " episodes per variant, seeds the collection never used) against the analysis of the same task with either set "
         "of models. The area between the predicted and the measured P(<code>"
      << esc(first.value("measure", "")) << "</code> by t) over [0, " << fmt(first.value("max_time", 0.0), 0)
      << " s] is in seconds (the Wasserstein distance of the two times to the outcome); smaller is closer.</p>";
    h << "<table id='identification-comparison'><tr><th>task</th><th>models</th><th>eventual probability</th>"
         "<th>measured</th><th>area between curves (s)</th><th>largest difference</th><th>states</th></tr>";
    for (const json& c : comparisons)
      for (const char* k : {"handwritten", "identified"}) {
        const json& e = c[k];
        h << "<tr><td>" << esc(c.value("label", "")) << "</td><td>"
          << (std::string(k) == "identified" ? "identified" : "hand-written") << "</td><td>"
          << fmt(e.value("prediction", 0.0)) << "</td><td>" << fmt(c.value("measured", 0.0)) << "</td><td>"
          << fmt(e.value("curve_area", 0.0)) << "</td><td>" << fmt(e.value("curve_largest", 0.0)) << "</td><td>"
          << e.value("states", 0) << "</td></tr>";
      }
    h << "</table><div class='curves'>";
    for (const json& c : comparisons)
      h << "<figure>" << identification_curve_svg(c) << "<figcaption>" << esc(c.value("label", "")) << ": P("
        << esc(c.value("measure", "")) << " by t), measured share of the fresh episodes (orange), hand-written (grey) "
        << "and identified (blue) models (Fig. 7.9).</figcaption></figure>";
    h << "</div>";
  }
  return h.str();
}

}  // namespace

void write_report(const std::string& dir, const std::string& html_path, const std::string& md_path) {
  const fs::path results_file = fs::path(dir) / "results.json";
  if (!fs::exists(results_file)) throw InputError({results_file.string(), 0}, "no results here (run tasknet launch or experiment first)");
  json results;
  try {
    results = json::parse(analysis::read_text_file(results_file.string()));
  } catch (const json::exception& e) {
    throw InputError({results_file.string(), 0}, std::string("not a results file: ") + e.what());
  }
  if (results.value("format", "") != "tasknet-results/1" || !results.contains("points"))
    throw InputError({results_file.string(), 0}, "expected 'format: tasknet-results/1' with 'points'");
  const std::vector<Row> rows = rows_of(results);
  std::vector<std::string> measures;
  for (const Row& r : rows)
    if (std::find(measures.begin(), measures.end(), r.measure) == measures.end()) measures.push_back(r.measure);
  const json& config = results.value("config", json::object());
  const std::string name = results.value("name", "");
  std::size_t inside = 0, judged = 0;
  for (const Row& r : rows)
    if (r.inside) {
      ++judged;
      inside += *r.inside;
    }

  std::ostringstream h;
  h << "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>TaskNet report: " << esc(name) << "</title>"
    << "<style>body{font-family:system-ui,sans-serif;max-width:980px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}"
       "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:4px 8px;text-align:left}"
       "th{background:#f0f0f0}.inside{color:#17803d;font-weight:600}.outside{color:#c62828;font-weight:600}"
       "code,pre{background:#f5f5f5}pre{padding:8px;overflow:auto}.curves{display:flex;flex-wrap:wrap;gap:12px}"
       "figure{margin:0}figcaption{font-size:13px;color:#555}</style></head><body>";
  h << "<h1>Predicted vs measured: " << esc(name) << "</h1>";
  h << "<p>This page compares what TaskNet's analysis of the plan <em>predicted</em> with what a team of robot processes "
       "<em>did</em> when it ran the same plan. Each <strong>point</strong> is one setting of the parameters (for "
       "example a message-loss probability); for each point the robots ran a number of episodes over real DDS, and every "
       "named measure (for example “the pass succeeded”) was counted. A measurement is shown with its 95 % Wilson "
       "interval; the verdict says whether the prediction lies inside it.</p>";
  h << "<p><strong>Scenario:</strong> " << esc(results.value("scenario", "")) << "<br><strong>World:</strong> "
    << esc(config.value("world", "")) << " (gspn: the plan's own stochastic models; ode: the physical soccer field)"
    << "<br><strong>From:</strong> " << esc(results.value("source", "")) << "</p>";
  if (!results.value("description", "").empty()) h << "<p>" << esc(results.value("description", "")) << "</p>";
  h << "<p id='summary'><strong>" << inside << " of " << judged
    << "</strong> predictions lie inside the measured interval.</p>";
  h << "<h2>Verdicts</h2><table id='verdicts'><tr><th>point</th><th>parameters</th><th>measure</th><th>predicted</th>"
       "<th>measured</th><th>95 % interval</th><th>verdict</th></tr>";
  for (const Row& r : rows) {
    h << "<tr class='point-row' data-point='" << esc(r.point) << "'><td>" << esc(r.point) << "</td><td>" << esc(r.label)
      << "</td><td>" << esc(r.measure) << "</td><td>" << (r.prediction ? fmt(*r.prediction) : "—") << "</td><td>"
      << fmt(r.proportion) << " (" << r.count << "/" << r.n << ")</td><td>[" << fmt(r.lo) << ", " << fmt(r.hi)
      << "]</td><td class='" << (r.inside ? (*r.inside ? "inside'>inside" : "outside'>outside") : "'>—") << "</td></tr>";
  }
  h << "</table>";
  bool any_share = false;
  for (const json& p : results["points"])
    for (const auto& [name, m] : object_at(p, "measures").items()) any_share = any_share || m.contains("time_share");
  if (any_share) {
    h << "<h2>Share of time</h2><p>The fraction of simulated time each measure held, averaged over the episodes "
         "(each episode one batch; 95 % normal interval of the batch means), against the analyser's steady-state "
         "probability. This is the comparison that counts for plans that play on (a ball reset after a goal, "
         "Table 6.4); for plans that end it mostly reflects the end state.</p>"
         "<table id='time-share'><tr><th>point</th><th>measure</th><th>predicted (steady state)</th>"
         "<th>measured share</th><th>95 % interval</th><th>verdict</th></tr>";
    for (const json& p : results["points"]) {
      for (const auto& [name, m] : object_at(p, "measures").items()) {
        if (!m.contains("time_share")) continue;
        const json& ts = m["time_share"];
        const double lo = ts["interval"][0], hi = ts["interval"][1];
        std::string verdict = "—";
        if (m.contains("prediction")) {
          const double pr = m["prediction"];
          verdict = pr >= lo - 1e-12 && pr <= hi + 1e-12 ? "inside" : "outside";
        }
        h << "<tr><td>" << esc(p.value("label", p.value("id", ""))) << "</td><td>" << esc(name) << "</td><td>"
          << (m.contains("prediction") ? fmt(m["prediction"].get<double>(), 4) : "—") << "</td><td>"
          << fmt(ts["mean"].get<double>(), 4) << "</td><td>[" << fmt(lo, 4) << ", " << fmt(hi, 4) << "]</td><td class='"
          << (verdict == "—" ? "" : verdict) << "'>" << verdict << "</td></tr>";
      }
    }
    h << "</table>";
  }
  for (const std::string& m : measures) {
    h << "<h2>" << esc(m) << "</h2><figure class='plot'>" << comparison_svg(rows, m)
      << "<figcaption>Predicted (blue) and measured (orange, with its 95 % interval) for each point.</figcaption></figure>";
  }
  bool any_curve = false;
  for (const json& p : results["points"]) any_curve = any_curve || !p.value("curve", json::object()).empty();
  if (any_curve) {
    h << "<h2>Over time</h2><p>The predicted probability that the episode's end condition (<code>"
      << esc(config.value("until", "")) << "</code>) holds by time t, against the share of episodes in which it did.</p>"
      << "<div class='curves'>";
    for (const json& p : results["points"]) {
      const json curve = p.value("curve", json::object());
      if (curve.empty()) continue;
      const std::string label = p.value("label", p.value("id", ""));
      h << "<figure>" << curve_svg(curve, label) << "<figcaption>" << esc(label) << "</figcaption></figure>";
    }
    h << "</div>";
  }
  if (results.contains("identification")) h << identification_section(results["identification"]);
  h << "<h2>Messages</h2><table id='messages'><tr><th>point</th><th>sent</th><th>dropped</th><th>delivered</th>"
       "<th>discarded (receiver not listening)</th><th>rejected</th></tr>";
  for (const json& p : results["points"]) {
    const json msg = p.value("messages", json::object());
    h << "<tr><td>" << esc(p.value("label", p.value("id", ""))) << "</td>";
    for (const char* k : {"sent", "dropped", "delivered", "discarded", "rejected"}) h << "<td>" << msg.value(k, 0) << "</td>";
    h << "</tr>";
  }
  h << "</table>";
  h << "<h2>Time share per action</h2><table id='actions'><tr><th>point</th><th>action</th><th>share of simulated time</th></tr>";
  for (const json& p : results["points"])
    for (const auto& [a, share] : object_at(p, "action_share").items())
      h << "<tr><td>" << esc(p.value("label", p.value("id", ""))) << "</td><td>" << esc(a) << "</td><td>"
        << fmt(share.get<double>()) << "</td></tr>";
  h << "</table>";
  h << "<h2>Logical verdicts of the model</h2><table id='logic'><tr><th>check</th><th>holds</th><th>detail</th></tr>";
  if (!results["points"].empty())
    for (const json& v : object_at(results["points"][0], "verdicts"))
      h << "<tr><td>" << esc(v.value("name", "")) << "</td><td>" << (v.value("holds", false) ? "yes" : "no") << "</td><td>"
        << esc(v.value("detail", "")) << "</td></tr>";
  h << "</table>";
  h << "<h2>Episodes</h2><table><tr><th>point</th><th>episodes</th><th>how they ended</th><th>wall time</th></tr>";
  for (const json& p : results["points"]) {
    std::string ends;
    for (const auto& [k, v] : object_at(p, "ends").items()) ends += k + " " + v.dump() + " ";
    h << "<tr><td>" << esc(p.value("label", p.value("id", ""))) << "</td><td>" << p.value("episodes", 0) << "</td><td>"
      << esc(ends) << "</td><td>" << fmt(p.value("seconds", 0.0), 1) << " s</td></tr>";
  }
  h << "</table>";
  h << "<h2>Configuration</h2><pre>" << esc(config.dump(2)) << "</pre><p>Versions: " << esc(results.value("versions", json::object()).dump())
    << "</p></body></html>\n";
  analysis::write_file_atomically(html_path, h.str());

  std::ostringstream md;
  md << "# Predicted vs measured: " << name << "\n\n" << inside << " of " << judged
     << " predictions lie inside the measured 95 % Wilson interval.\n\n"
     << "| point | parameters | measure | predicted | measured | 95 % interval | verdict |\n|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    md << "| " << r.point << " | " << r.label << " | " << r.measure << " | " << (r.prediction ? fmt(*r.prediction) : "—")
       << " | " << fmt(r.proportion) << " (" << r.count << "/" << r.n << ") | [" << fmt(r.lo) << ", " << fmt(r.hi)
       << "] | " << (r.inside ? (*r.inside ? "inside" : "outside") : "—") << " |\n";
  if (results.contains("identification") && results["identification"].contains("comparisons")) {
    md << "\n## Identification\n\n| task | area between P(by t) curves, hand-written (s) | identified (s) | eventual "
          "probability measured | hand-written | identified |\n|---|---|---|---|---|---|\n";
    for (const json& c : results["identification"]["comparisons"])
      md << "| " << c.value("label", "") << " | " << fmt(c["handwritten"].value("curve_area", 0.0)) << " | "
         << fmt(c["identified"].value("curve_area", 0.0)) << " | " << fmt(c.value("measured", 0.0)) << " | "
         << fmt(c["handwritten"].value("prediction", 0.0)) << " | " << fmt(c["identified"].value("prediction", 0.0))
         << " |\n";
  }
  md << "\nWorld: " << config.value("world", "") << "; scenario: " << results.value("scenario", "") << "\n";
  analysis::write_file_atomically(md_path, md.str());
}

}  // namespace tasknet::runtime
