// tasknet report: one self-contained HTML page (inline SVG, no scripts, no network) and a
// Markdown summary from results.json.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "report_parts.hpp"
#include "run_record.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/launch/launch.hpp"
#include "tasknet/runs/episodes.hpp"

namespace tasknet::runtime {

namespace fs = std::filesystem;
using nlohmann::json;
using tasknet::InputError;

namespace {

std::string label_of(const json& p) {
  std::string label = p.value("label", "");
  if (label.empty())
    for (const auto& [k, v] : object_at(p, "parameters").items())
      label +=
          (label.empty() ? "" : ", ") + k + "=" + (v.is_string() ? v.get<std::string>() : v.dump());
  return label.empty() ? "(scenario as written)" : label;
}

// One measure of one point: what was measured and what each model predicted.
struct Row {
  std::string point, label, measure;
  std::optional<double> handwritten, identified;
  std::optional<bool> handwritten_inside, identified_inside;
  // A simulated prediction's two-sample test ("method, p = …"); none for an exact one.
  std::optional<std::string> handwritten_test, identified_test;
  std::uint64_t count = 0, n = 0;
  double proportion = 0, lo = 0, hi = 1;
  bool complete = true;
};

std::optional<std::string> test_text(const json& m, const char* key) {
  if (!m.contains(key)) return std::nullopt;
  const json& t = m[key];
  return "p = " + fmt(t.value("p_value", 0.0), 3) + ", " + t.value("method", "") + " at " +
         fmt(100 * t.value("level", 0.99), 0) + " %";
}

std::vector<Row> rows_of(const json& results) {
  std::vector<Row> rows;
  for (const json& p : results["points"]) {
    for (const auto& [name, m] : object_at(p, "measures").items()) {
      Row r;
      r.point = p.value("id", "point-0");
      r.label = label_of(p);
      r.measure = name;
      r.complete = p.value("complete", false);
      if (m.contains("prediction")) r.handwritten = m["prediction"].get<double>();
      if (m.contains("identified_prediction"))
        r.identified = m["identified_prediction"].get<double>();
      if (m.contains("inside")) r.handwritten_inside = m["inside"].get<bool>();
      if (m.contains("identified_inside")) r.identified_inside = m["identified_inside"].get<bool>();
      r.handwritten_test = test_text(m, "prediction_test");
      r.identified_test = test_text(m, "identified_prediction_test");
      r.count = m.value("count", std::uint64_t{0});
      r.n = m.value("n", std::uint64_t{0});
      r.proportion = m.value("proportion", 0.0);
      if (m.contains("interval")) {
        r.lo = m["interval"][0];
        r.hi = m["interval"][1];
      }
      rows.push_back(r);
    }
  }
  return rows;
}

// How the statistical engine made the points' predictions, and how they are judged: one
// sentence per simulated prediction, empty when every prediction is exact.
std::string engine_notes(const json& results) {
  std::string out;
  for (const json& p : results["points"])
    for (const auto& [key, engine] : object_at(p, "prediction_engine").items()) {
      if (engine.value("engine", "") != "simulation") continue;
      const json sim = engine.value("simulation", json::object());
      const std::string why = sim.value("why", "");
      out += std::string(out.empty() ? "" : " ") + p.value("id", "point-0") + ": the " +
             (key == "handwritten" ? "hand-written" : "identified") +
             " prediction comes from the statistical engine" +
             (why.empty() ? "" : " (" + why + ")") + ", " + sim.value("path_method", "") + ", " +
             fmt(100 * sim.value("confidence", 0.99), 0) +
             " % intervals; its verdicts are two-sample tests at 99 % (two-proportion z-test for "
             "the share of episodes, z-test of means for the share of time), not a point inside "
             "the measured interval.";
    }
  return out;
}

// Messages that reached a receiver not running its Recv were discarded by the robots, where the
// hand_over model keeps them in flight until the receiver listens: the predictions assumed none.
std::string unheard_notes(const json& results) {
  std::string out;
  for (const json& p : results["points"]) {
    const json messages = object_at(p, "messages");
    const std::uint64_t unheard = messages.value("unheard", std::uint64_t{0});
    if (unheard == 0) continue;
    out += std::string(out.empty() ? "" : " ") + p.value("id", "point-0") + ": " +
           std::to_string(unheard) + " of " +
           std::to_string(messages.value("sent", std::uint64_t{0})) +
           " messages reached a receiver that was not listening and were discarded; the "
           "hand_over model keeps such a message until the receiver listens, so its "
           "predictions do not hold for this run (comm.semantics: rendezvous models what the "
           "robots then do, docs/model-format.md).";
  }
  return out;
}

// Why points have no prediction to judge (the launch skipped it, or the analysis failed), and
// whose intervals say less than they seem: one sentence per point, empty when all is well.
std::string prediction_notes(const json& results) {
  std::string out;
  for (const json& p : results["points"]) {
    for (const auto& [key, what] : {std::pair{"prediction_error", "hand-written"},
                                    std::pair{"identified_error", "identified"}}) {
      if (!p.contains(key)) continue;
      out += std::string(out.empty() ? "" : " ") + p.value("id", "point-0") + " has no " + what +
             " prediction: " + p.value(key, "") + ".";
    }
  }
  return out;
}

// The verdict of one prediction, or why there is none (no data, a run that did not finish): an
// exact prediction lies inside the measured interval or outside; a simulated one agrees with the
// measurement or differs from it by a two-sample test.
std::string verdict_text(const Row& r, const std::optional<double>& prediction,
                         const std::optional<bool>& inside,
                         const std::optional<std::string>& test = std::nullopt) {
  if (!prediction) return "—";
  if (r.n == 0) return "no verdict: no episodes";
  if (!r.complete) return "no verdict: the run did not finish";
  if (!inside) return "—";
  if (test) return std::string(*inside ? "agrees" : "differs") + " (" + *test + ")";
  return *inside ? "inside" : "outside";
}

// Whether a verdict text judged the prediction good, bad, or not at all.
std::string verdict_class(const std::string& v) {
  if (v == "inside" || v.rfind("agrees", 0) == 0) return "inside";
  if (v == "outside" || v.rfind("differs", 0) == 0) return "outside";
  return "none";
}

std::string verdict_cell(const Row& r, const std::optional<double>& prediction,
                         const std::optional<bool>& inside,
                         const std::optional<std::string>& test) {
  const std::string v = verdict_text(r, prediction, inside, test);
  return "<td class='" + verdict_class(v) + "'>" + esc(v) + "</td>";
}

struct Tally {
  std::size_t inside = 0, judged = 0;
};
Tally tally(const std::vector<Row>& rows, bool identified) {
  Tally t;
  for (const Row& r : rows) {
    const std::string v =
        identified ? verdict_text(r, r.identified, r.identified_inside, r.identified_test)
                   : verdict_text(r, r.handwritten, r.handwritten_inside, r.handwritten_test);
    if (verdict_class(v) == "none") continue;
    ++t.judged;
    t.inside += verdict_class(v) == "inside";
  }
  return t;
}

// Predicted (blue circles: hand-written; green diamonds: identified) and measured with its
// interval (orange squares, whiskers) per point, on a 0–1 axis.
std::string comparison_svg(const std::vector<Row>& rows, const std::string& measure) {
  std::vector<const Row*> rs;
  for (const Row& r : rows)
    if (r.measure == measure) rs.push_back(&r);
  // Labels turn when they would not fit side by side (many points, or the long labels of a sweep
  // over two parameters: at most about 6.5 px per character at this size); turned ones need room
  // below the plot, above the legend.
  std::size_t longest = 0;
  for (const Row* r : rs) longest = std::max(longest, r->label.size());
  const int w = 640, left = 60, right = 20, top = 20;
  const double pw = w - left - right, ph = 210;
  const bool turn =
      rs.size() > 6 || 6.5 * static_cast<double>(longest) >
                           pw / static_cast<double>(std::max<std::size_t>(rs.size(), 1));
  const double label_depth = turn ? 6.5 * static_cast<double>(longest) * 0.574 + 12 : 16;
  const int h = static_cast<int>(top + ph + 14 + label_depth + 36);
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h
    << "' role='img' aria-label='" << esc(measure) << ": predicted and measured'>";
  s << "<rect x='" << left << "' y='" << top << "' width='" << pw << "' height='" << ph
    << "' fill='#fafafa' stroke='#ccc'/>";
  for (int i = 0; i <= 4; ++i) {
    const double y = top + ph * (1 - i / 4.0);
    s << "<line x1='" << left << "' x2='" << left + pw << "' y1='" << y << "' y2='" << y
      << "' stroke='#e3e3e3'/>";
    s << "<text x='" << left - 8 << "' y='" << y + 4 << "' font-size='11' text-anchor='end'>"
      << fmt(i / 4.0, 2) << "</text>";
  }
  const std::size_t n = rs.size();
  auto Y = [&](double v) { return top + ph * (1 - v); };
  for (std::size_t i = 0; i < n; ++i) {
    const double x = left + pw * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
    const Row& r = *rs[i];
    s << "<line class='interval' x1='" << x + 8 << "' x2='" << x + 8 << "' y1='" << Y(r.lo)
      << "' y2='" << Y(r.hi) << "' stroke='#d9730d' stroke-width='2'/>";
    s << "<rect class='measured' x='" << x + 4 << "' y='" << Y(r.proportion) - 4
      << "' width='8' height='8' fill='#d9730d'>"
      << "<title>measured " << fmt(r.proportion) << " (" << r.count << "/" << r.n
      << ")</title></rect>";
    if (r.handwritten)
      s << "<circle class='predicted' cx='" << x - 8 << "' cy='" << Y(*r.handwritten)
        << "' r='5' fill='#2f6fdf'><title>"
        << "hand-written " << fmt(*r.handwritten) << "</title></circle>";
    if (r.identified) {
      const double y = Y(*r.identified);
      s << "<polygon class='identified' points='" << x << "," << y - 6 << " " << x + 5 << "," << y
        << " " << x << "," << y + 6 << " " << x - 5 << "," << y
        << "' fill='#17803d'><title>identified " << fmt(*r.identified) << "</title></polygon>";
    }
    const double ly = top + ph + 14;
    if (turn)
      s << "<text x='" << x << "' y='" << ly
        << "' font-size='10' text-anchor='end' transform='rotate(-35 " << x << " " << ly << ")'>"
        << esc(r.label) << "</text>";
    else
      s << "<text x='" << x << "' y='" << ly << "' font-size='11' text-anchor='middle'>"
        << esc(r.label) << "</text>";
  }
  s << "<circle cx='" << left + 10 << "' cy='" << h - 18 << "' r='5' fill='#2f6fdf'/><text x='"
    << left + 20 << "' y='" << h - 14 << "' font-size='12'>hand-written</text>";
  s << "<polygon points='" << left + 130 << "," << h - 24 << " " << left + 135 << "," << h - 18
    << " " << left + 130 << "," << h - 12 << " " << left + 125 << "," << h - 18
    << "' fill='#17803d'/><text x='" << left + 142 << "' y='" << h - 14
    << "' font-size='12'>identified</text>";
  s << "<rect x='" << left + 230 << "' y='" << h - 22
    << "' width='8' height='8' fill='#d9730d'/><text x='" << left + 244 << "' y='" << h - 14
    << "' font-size='12'>measured, with its 95 % Wilson interval</text>";
  s << "</svg>";
  return s.str();
}

std::string point_curve_svg(const json& curve, const std::string& label) {
  std::vector<Curve> curves = {{&curve["measured"], "measured-curve", "#d9730d", "measured", true},
                               {&curve["predicted"], "predicted-curve", "#2f6fdf", "hand-written"}};
  if (curve.contains("identified"))
    curves.push_back({&curve["identified"], "identified-curve", "#17803d", "identified"});
  return curves_svg(curve["times"], curve["times"].size(), curves, "curve " + label, 440, 250);
}

std::string page_head(const std::string& name) {
  return "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>TaskNet report: " +
         esc(name) +
         "</title><style>body{font-family:system-ui,sans-serif;max-width:1000px;margin:2em "
         "auto;padding:0 1em;"
         "color:#222;line-height:1.45}table{border-collapse:collapse;margin:1em 0}td,th{border:1px "
         "solid #ccc;"
         "padding:4px "
         "8px;text-align:left;vertical-align:top}th{background:#f0f0f0}.inside{color:#17803d;"
         "font-weight:600}.outside{color:#c62828;font-weight:600}.none{color:#666}code,pre{"
         "background:#f5f5f5}"
         "pre{padding:8px;overflow:auto}.curves{display:flex;flex-wrap:wrap;gap:12px}figure{margin:"
         "0}"
         "figcaption{font-size:13px;color:#555}.note{color:#555}</style></head><body>";
}

std::string intro(const json& results, const json& config, bool identified) {
  std::ostringstream h;
  h << "<h1>Predicted vs measured: " << esc(results.value("name", "")) << "</h1>";
  h << "<p>This page compares what TaskNet's analysis of the plan <em>predicted</em> with what a "
       "team of robot processes "
       "<em>did</em> when it ran the same plan. Each <strong>point</strong> is one setting of the "
       "parameters (for "
       "example a message-loss probability); for each point the robots ran a number of episodes "
       "over real DDS, and every "
       "named measure (for example “the pass succeeded”) was counted where each episode ended. A "
       "measurement is shown "
       "with its 95 % Wilson interval; a verdict says whether the prediction — the probability "
       "that the measure holds "
       "at the episode's end, by <code>max_time</code> at the latest — lies inside it.";
  if (identified)
    h << " Two predictions are compared: the <strong>hand-written</strong> models of the scenario, "
         "and the "
         "<strong>identified</strong> ones that <code>tasknet identify</code> estimated from "
         "earlier runs.";
  h << "</p><p><strong>Scenario:</strong> " << esc(results.value("scenario", ""))
    << "<br><strong>World:</strong> " << esc(config.value("world", ""))
    << " (gspn: the plan's own stochastic models; ode: the physical soccer field)";
  if (!results.value("source", "").empty())
    h << "<br><strong>From:</strong> " << esc(results.value("source", ""));
  h << "</p>";
  if (!results.value("description", "").empty())
    h << "<p>" << esc(results.value("description", "")) << "</p>";
  return h.str();
}

// How the summary says a prediction was judged good: inside the measured interval, or (with any
// simulated prediction) agreeing with the measurement.
std::string judged_text(bool simulated, const char* interval) {
  return simulated ? std::string(
                         " hand-written predictions agree with the measurement (an exact "
                         "one inside its ") +
                         interval + ", a simulated one by a two-sample test at 99 %)"
                   : std::string(" hand-written predictions lie inside the measured ") + interval;
}

// Text from a run (a point's label, a sweep value) inside a Markdown table cell or list item:
// a line break or a '|' would end the cell or the table and let the text write Markdown.
std::string md_cell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\n' || c == '\r')
      out += ' ';
    else if (c == '|' || c == '<')
      out += std::string("\\") + c;
    else
      out += c;
  }
  return out;
}

// "Timing: 3 of 4 hand-written P(end by t) curves agree ..." over the finished points.
std::string timing_summary(const json& results) {
  std::size_t agree = 0, judged = 0;
  for (const json& p : results["points"]) {
    if (!p.value("complete", false)) continue;
    const json tests = object_at(object_at(p, "curve"), "ks_test");
    if (!tests.contains("handwritten")) continue;
    ++judged;
    agree += tests["handwritten"].value("agrees", false);
  }
  if (judged == 0) return "";
  return "Timing: " + std::to_string(agree) + " of " + std::to_string(judged) +
         " hand-written P(end by t) curves agree with the measured ones (Kolmogorov–Smirnov at "
         "99 %).";
}

// Why nothing could be judged: said instead of "0 of 0 ... inside".
std::string no_verdict_text(const std::vector<Row>& rows) {
  std::size_t episodes = 0, unfinished = 0;
  for (const Row& r : rows) episodes += r.n, unfinished += !r.complete;
  if (rows.empty()) return "the results hold no measure.";
  if (unfinished == rows.size())
    return episodes == 0 ? "the run stopped before any episode finished."
                         : "the run did not finish (interrupted or stopped), so its episodes "
                           "judge no prediction.";
  if (episodes == 0) return "no episode finished.";
  return "no measure has a prediction to judge.";
}

std::string summary(const std::vector<Row>& rows, bool identified, const std::string& missing,
                    bool simulated, const std::string& timing) {
  std::ostringstream h;
  const Tally hw = tally(rows, false), id = tally(rows, true);
  if (hw.judged == 0 && id.judged == 0) {
    h << "<p id='summary'><strong>No verdict</strong>: " << esc(no_verdict_text(rows));
    if (!missing.empty()) h << " " << esc(missing);
    h << "</p>";
    return h.str();
  }
  h << "<p id='summary'><strong>" << hw.inside << " of " << hw.judged << "</strong>"
    << judged_text(simulated, "interval");
  if (identified)
    h << "; <strong id='identified-summary'>" << id.inside << " of " << id.judged
      << "</strong> identified ones";
  h << ".";
  std::size_t without = 0;
  for (const Row& r : rows) without += r.n == 0 || !r.complete;
  if (without)
    h << " " << without << " row(s) have no verdict (no episodes, or a run that did not finish).";
  if (!missing.empty()) h << " " << esc(missing);
  if (!timing.empty()) h << " <span id='timing-summary'>" << esc(timing) << "</span>";
  h << "</p>";
  return h.str();
}

std::string verdict_table(const std::vector<Row>& rows, bool identified) {
  std::ostringstream h;
  h << "<h2>Verdicts</h2><p class='note'>Per point and measure: the share of episodes in which the "
       "measure held at the "
       "end, its 95 % Wilson interval, and each prediction with its verdict.</p><table "
       "id='verdicts'><tr><th>point</th>"
       "<th>parameters</th><th>measure</th><th>measured</th><th>95 % "
       "interval</th><th>hand-written</th><th>verdict</th>";
  if (identified) h << "<th>identified</th><th>verdict</th>";
  h << "</tr>";
  for (const Row& r : rows) {
    h << "<tr class='point-row' data-point='" << esc(r.point) << "'><td>" << esc(r.point)
      << "</td><td>" << esc(r.label) << "</td><td>" << esc(r.measure) << "</td><td>"
      << fmt(r.proportion) << " (" << r.count << "/" << r.n << ")</td><td>[" << fmt(r.lo) << ", "
      << fmt(r.hi) << "]</td><td>" << (r.handwritten ? fmt(*r.handwritten) : "—") << "</td>"
      << verdict_cell(r, r.handwritten, r.handwritten_inside, r.handwritten_test);
    if (identified)
      h << "<td>" << (r.identified ? fmt(*r.identified) : "—") << "</td>"
        << verdict_cell(r, r.identified, r.identified_inside, r.identified_test);
    h << "</tr>";
  }
  h << "</table>";
  return h.str();
}

// Whether every episode of the point ran to max_time: only then is its share of time the
// quantity the analysis predicts (a plan that plays on).
bool ran_to_horizon(const json& p) {
  const json& ends = object_at(p, "ends");
  std::size_t other = 0;
  for (const auto& [k, v] : ends.items()) other += k != "max-time" ? v.get<std::size_t>() : 0;
  return !ends.empty() && other == 0;
}

// A predicted share against the measured one: inside the measured interval or not (an exact
// prediction), or the two-sample test of the means (a simulated one).
std::string share_verdict(const json& ts, const std::string& key, double lo, double hi) {
  if (ts.contains(key + "_test")) {
    const json& t = ts[key + "_test"];
    return std::string(t.value("agree", false) ? "agrees" : "differs") +
           " (p = " + fmt(t.value("p_value", 0.0), 3) + ", " + t.value("method", "") + " at " +
           fmt(100 * t.value("level", 0.99), 0) + " %)";
  }
  const double p = ts[key];
  return p >= lo - 1e-12 && p <= hi + 1e-12 ? "inside" : "outside";
}

std::string share_table(const json& results) {
  bool any = false;
  for (const json& p : results["points"])
    for (const auto& [name, m] : object_at(p, "measures").items())
      any = any || m.contains("time_share");
  if (!any) return "";
  bool comparable_any = false;
  for (const json& p : results["points"]) comparable_any = comparable_any || ran_to_horizon(p);
  if (!comparable_any)
    return "<h2>Share of time</h2><p class='note' id='time-share-none'>No share-of-time "
           "comparison: every episode ended when the plan did, before max_time, and the share of "
           "time is predicted for runs that play on to max_time (a plan like Table 6.4's).</p>";
  std::ostringstream h;
  h << "<h2>Share of time</h2><p class='note'>The fraction of simulated time each measure held, "
       "averaged over the "
       "episodes (each episode one batch; 95 % normal interval of the batch means), against the "
       "predicted mean of the "
       "probability over [0, max_time]. The two are comparable only when every episode runs to "
       "max_time (a plan that "
       "plays on, Table 6.4); for a plan that ends when its goal is reached the row has no "
       "verdict, nor when every episode gave the same share (no interval to compare with).</p>"
       "<table id='time-share'><tr><th>point</th><th>measure</th><th>measured share</th><th>95 % "
       "interval</th>"
       "<th>hand-written</th><th>identified</th><th>verdict</th></tr>";
  for (const json& p : results["points"]) {
    const bool comparable = ran_to_horizon(p);
    for (const auto& [name, m] : object_at(p, "measures").items()) {
      if (!m.contains("time_share")) continue;
      const json& ts = m["time_share"];
      const double lo = ts["interval"][0], hi = ts["interval"][1];
      std::string verdict = "no verdict: the episodes end when the plan does, not at max_time";
      if (comparable && !(hi > lo)) {
        // Every episode gave the same share: a zero-width interval that no prediction but that
        // very number could be inside — nothing to compare with.
        verdict = "no verdict: every episode gave the same share (an interval of width 0)";
      } else if (comparable && ts.contains("prediction")) {
        verdict = share_verdict(ts, "prediction", lo, hi);
        if (ts.contains("identified_prediction"))
          verdict += " (identified: " + share_verdict(ts, "identified_prediction", lo, hi) + ")";
      } else if (comparable) {
        verdict = "—";
      }
      const std::string css = verdict_class(verdict.substr(0, verdict.find(' ')));
      h << "<tr><td>" << esc(label_of(p)) << "</td><td>" << esc(name) << "</td><td>"
        << fmt(ts["mean"].get<double>(), 4) << "</td><td>[" << fmt(lo, 4) << ", " << fmt(hi, 4)
        << "]</td><td>"
        << (ts.contains("prediction") ? fmt(ts["prediction"].get<double>(), 4) : "—") << "</td><td>"
        << (ts.contains("identified_prediction") ? fmt(ts["identified_prediction"].get<double>(), 4)
                                                 : "—")
        << "</td><td class='" << css << "'>" << esc(verdict) << "</td></tr>";
    }
  }
  h << "</table>";
  return h.str();
}

// "agrees (critical 0.094, 300 episodes)", "differs (...)", or why there is no verdict.
std::string timing_verdict(const json& p, const char* which) {
  const json tests = object_at(object_at(p, "curve"), "ks_test");
  if (!tests.contains(which)) return "—";
  if (!p.value("complete", false)) return "no verdict: the run did not finish";
  const json& t = tests[which];
  return std::string(t.value("agrees", false) ? "agrees" : "differs") + " (critical " +
         fmt(t.value("critical", 0.0)) + " at 99 %, " + std::to_string(t.value("episodes", 0ull)) +
         " episodes)";
}

std::string over_time(const json& results, const json& config) {
  bool any = false;
  for (const json& p : results["points"]) any = any || !p.value("curve", json::object()).empty();
  if (!any) return "";
  std::ostringstream h;
  h << "<h2>Over time</h2><p class='note'>The predicted probability that the episode's end "
       "condition (<code>"
    << esc(config.value("until", ""))
    << "</code>) holds by time t, against the share of episodes in which it did. The "
       "table gives the largest gap between the curves on this grid (the Kolmogorov–Smirnov "
       "distance) and its verdict: the curves agree when the gap is at most the critical "
       "distance of the test at 99 % for the episodes measured (widened by a simulated "
       "prediction's own error). The grid can only miss a larger gap, so a 'differs' is "
       "certain.</p>";
  h << "<table id='curve-distance'><tr><th>point</th><th>hand-written</th><th>verdict</th>"
       "<th>identified</th><th>verdict</th></tr>";
  for (const json& p : results["points"]) {
    const json ks = object_at(object_at(p, "curve"), "ks");
    if (ks.empty()) continue;
    h << "<tr><td>" << esc(label_of(p)) << "</td>";
    for (const char* which : {"handwritten", "identified"}) {
      const std::string verdict = timing_verdict(p, which);
      h << "<td>" << (ks.contains(which) ? fmt(ks[which].get<double>()) : "—") << "</td><td class='"
        << verdict_class(verdict.substr(0, verdict.find(' '))) << "'>" << esc(verdict) << "</td>";
    }
    h << "</tr>";
  }
  h << "</table><div class='curves'>";
  for (const json& p : results["points"]) {
    const json curve = p.value("curve", json::object());
    if (curve.empty() || !curve.contains("predicted")) continue;
    h << "<figure>" << point_curve_svg(curve, label_of(p)) << "<figcaption>" << esc(label_of(p))
      << "</figcaption></figure>";
  }
  h << "</div>";
  return h.str();
}

std::string run_tables(const json& results) {
  std::ostringstream h;
  h << "<h2>Messages</h2><table "
       "id='messages'><tr><th>point</th><th>sent</th><th>dropped</th><th>delivered</th>"
       "<th>discarded (receiver not listening)</th><th>rejected</th></tr>";
  for (const json& p : results["points"]) {
    const json msg = p.value("messages", json::object());
    h << "<tr><td>" << esc(label_of(p)) << "</td>";
    for (const char* k : {"sent", "dropped", "delivered", "discarded", "rejected"})
      h << "<td>" << msg.value(k, 0) << "</td>";
    h << "</tr>";
  }
  h << "</table><h2>Time share per action</h2><table id='actions'><tr><th>point</th><th>action</th>"
       "<th>share of simulated time</th></tr>";
  for (const json& p : results["points"])
    for (const auto& [a, share] : object_at(p, "action_share").items())
      h << "<tr><td>" << esc(label_of(p)) << "</td><td>" << esc(a) << "</td><td>"
        << fmt(share.get<double>()) << "</td></tr>";
  h << "</table>";
  h << "<h2>Episodes</h2><p class='note'>An aborted episode lost a robot on the way (it died or "
       "froze, and the run went on under the restart policy): it has no outcome and is counted in "
       "no measure above.</p><table id='episodes'><tr><th>point</th><th>finished</th><th>how they "
       "ended</th><th>aborted</th><th>wall time</th></tr>";
  for (const json& p : results["points"]) {
    std::string ends;
    for (const auto& [k, v] : object_at(p, "ends").items()) ends += k + " " + v.dump() + " ";
    std::string done = std::to_string(p.value("episodes", 0)) + " of " +
                       std::to_string(p.value("episodes_requested", 0));
    if (!p.value("complete", false))
      done +=
          " (did not finish" + (p.contains("failure") ? ": " + p.value("failure", "") : "") + ")";
    std::string aborted = std::to_string(p.value("episodes_aborted", 0));
    if (const std::string reasons = aborted_reasons_text(p); !reasons.empty())
      aborted += " (" + reasons + ")";
    h << "<tr><td>" << esc(label_of(p)) << "</td><td>" << esc(done) << "</td><td>" << esc(ends)
      << "</td><td>" << esc(aborted) << "</td><td>"
      << (p.contains("seconds") ? fmt(p.value("seconds", 0.0), 1) + " s" : "—") << "</td></tr>";
  }
  h << "</table>";
  return h.str();
}

std::string logic_table(const json& results) {
  std::ostringstream h;
  h << "<h2>Logical verdicts of the model</h2><p class='note'>Of the hand-written model at the "
       "first point (the logical "
       "verdicts do not depend on the swept rates).</p><table "
       "id='logic'><tr><th>check</th><th>holds</th><th>detail</th></tr>";
  if (!results["points"].empty())
    for (const json& v : object_at(results["points"][0], "verdicts"))
      h << "<tr><td>" << esc(v.value("name", "")) << "</td><td>"
        << (v.value("holds", false) ? "yes" : "no") << "</td><td>" << esc(v.value("detail", ""))
        << "</td></tr>";
  h << "</table>";
  return h.str();
}

}  // namespace

namespace {

// What one report shows at most: 10,000 rows render in about five seconds.
constexpr std::size_t kMaxReportRows = 10000;
constexpr std::uintmax_t kMaxResultsBytes = 64ull * 1024 * 1024;

// nlohmann's message without its "[json.exception.type_error.302] " tag.
std::string json_problem(const json::exception& e) {
  const std::string what = e.what();
  const auto tag_end = what.find("] ");
  return tag_end == std::string::npos ? what : what.substr(tag_end + 2);
}

void render_report(const fs::path& results_file, const json& results, const std::string& html_path,
                   const std::string& md_path);

}  // namespace

void write_report(const std::string& dir, const std::string& html_path,
                  const std::string& md_path) {
  const fs::path results_file = fs::path(dir) / "results.json";
  if (!fs::exists(results_file))
    throw InputError({results_file.string(), 0},
                     "no results here (run tasknet launch or experiment first)");
  // A report of a run's measures takes seconds; a file far larger than a sweep can write is
  // refused before it is read (a 340 MB results.json took 2 GB and minutes).
  std::error_code size_error;
  const auto bytes = fs::file_size(results_file, size_error);
  if (!size_error && bytes > kMaxResultsBytes)
    throw InputError({results_file.string(), 0},
                     "is " + std::to_string(bytes / (1024 * 1024)) +
                         " MB; a report reads at most " +
                         std::to_string(kMaxResultsBytes / (1024 * 1024)) +
                         " MB of results (tasknet writes a few kB per point)");
  json results;
  try {
    results = json::parse(analysis::read_text_file(results_file.string()));
  } catch (const json::exception& e) {
    throw InputError({results_file.string(), 1}, std::string("not a results file: ") + e.what());
  }
  if (!results.is_object() || results.value("format", "") != "tasknet-results/1" ||
      !results.contains("points") || !results["points"].is_array())
    throw InputError({results_file.string(), 1},
                     "expected 'format: tasknet-results/1' with 'points'");
  std::size_t rows = 0;
  for (const json& p : results["points"])
    if (p.is_object() && p.contains("measures") && p["measures"].is_object())
      rows += p["measures"].size();
  if (rows > kMaxReportRows)
    throw InputError({results_file.string(), 0},
                     "holds " + std::to_string(rows) +
                         " measure results (points × measures); a "
                         "report shows at most " +
                         std::to_string(kMaxReportRows) +
                         ": report a smaller experiment, or fewer measures");
  try {
    render_report(results_file, results, html_path, md_path);
  } catch (const json::exception& e) {
    // Values tasknet wrote are of known types: a file edited by hand or damaged is said so.
    throw InputError({results_file.string(), 0},
                     "a value is missing or of the wrong type (" + json_problem(e) +
                         "); the file was edited or damaged — run the launch or experiment again");
  }
}

namespace {

std::string report_html(const json& results, const json& config, const std::vector<Row>& rows,
                        const std::vector<std::string>& measures, bool identified) {
  std::ostringstream h;
  h << page_head(results.value("name", "")) << intro(results, config, identified)
    << summary(rows, identified, prediction_notes(results), !engine_notes(results).empty(),
               timing_summary(results));
  if (const std::string notes = engine_notes(results); !notes.empty())
    h << "<p id='engine-notes' class='note'>" << esc(notes) << "</p>";
  if (const std::string notes = unheard_notes(results); !notes.empty())
    h << "<p id='unheard-notes' class='note'>" << esc(notes) << "</p>";
  h << verdict_table(rows, identified) << differences_html(results);
  for (const std::string& m : measures)
    h << "<h2>" << esc(m) << "</h2><figure class='plot'>" << comparison_svg(rows, m)
      << "<figcaption>Measured (orange, with its 95 % interval) and predicted for each "
         "point.</figcaption></figure>";
  h << over_time(results, config) << share_table(results);
  if (results.contains("identification")) h << identification_section(results["identification"]);
  h << run_tables(results) << logic_table(results);
  h << "<h2>Configuration</h2><p class='note'>Of the first point; the others differ only in the "
       "swept parameters.</p><pre>"
    << esc(config.dump(2))
    << "</pre><p>Versions: " << esc(results.value("versions", json::object()).dump())
    << "</p></body></html>\n";
  return h.str();
}

// The Markdown title and the sentence of verdicts, with the notes on timing, missing
// predictions and the engine.
void md_verdicts(std::ostringstream& md, const json& results, const std::vector<Row>& rows,
                 bool identified) {
  const Tally hw = tally(rows, false), id = tally(rows, true);
  md << "# Predicted vs measured: " << results.value("name", "") << "\n\n";
  if (hw.judged == 0 && id.judged == 0) {
    md << "No verdict: " << no_verdict_text(rows);
  } else {
    md << hw.inside << " of " << hw.judged
       << judged_text(!engine_notes(results).empty(), "95 % Wilson interval");
    if (identified) md << "; " << id.inside << " of " << id.judged << " identified ones";
    md << ".";
  }
  if (const std::string timing = timing_summary(results); !timing.empty()) md << " " << timing;
  if (const std::string missing = prediction_notes(results); !missing.empty()) md << " " << missing;
  if (const std::string notes = engine_notes(results); !notes.empty()) md << "\n\n" << notes;
  if (const std::string notes = unheard_notes(results); !notes.empty()) md << "\n\n" << notes;
}

void md_rows_table(std::ostringstream& md, const std::vector<Row>& rows, bool identified) {
  md << "\n\n| point | parameters | measure | measured | 95 % interval | hand-written | verdict |"
     << (identified ? " identified | verdict |" : "") << "\n|---|---|---|---|---|---|---|"
     << (identified ? "---|---|" : "") << "\n";
  for (const Row& r : rows) {
    md << "| " << md_cell(r.point) << " | " << md_cell(r.label) << " | " << md_cell(r.measure)
       << " | " << fmt(r.proportion) << " (" << r.count << "/" << r.n << ") | [" << fmt(r.lo)
       << ", " << fmt(r.hi) << "] | " << (r.handwritten ? fmt(*r.handwritten) : "—") << " | "
       << verdict_text(r, r.handwritten, r.handwritten_inside, r.handwritten_test) << " |";
    if (identified)
      md << " " << (r.identified ? fmt(*r.identified) : "—") << " | "
         << verdict_text(r, r.identified, r.identified_inside, r.identified_test) << " |";
    md << "\n";
  }
}

// The Kolmogorov–Smirnov gaps of the points that have them (nothing when none has).
void md_curve_gaps(std::ostringstream& md, const json& results) {
  bool curves = false;
  for (const json& p : results["points"])
    curves = curves || !object_at(object_at(p, "curve"), "ks").empty();
  if (curves) {
    md << "\nLargest gap between predicted and measured P(end by t) (Kolmogorov–Smirnov, on the "
          "time grid) and the test's verdict at 99 %:\n\n| point | hand-written | verdict | "
          "identified | verdict |\n|---|---|---|---|---|\n";
    for (const json& p : results["points"]) {
      const json ks = object_at(object_at(p, "curve"), "ks");
      if (ks.empty()) continue;
      md << "| " << md_cell(label_of(p));
      for (const char* which : {"handwritten", "identified"})
        md << " | " << (ks.contains(which) ? fmt(ks[which].get<double>()) : "—") << " | "
           << timing_verdict(p, which);
      md << " |\n";
    }
  }
}

// The first five departures and the per-task comparisons of the identification section.
void md_identification(std::ostringstream& md, const json& ident) {
  if (!ident.value("departures", json::array()).empty()) {
    md << "\nWhere the hand-written models depart most from what the robots did:\n\n";
    std::size_t k = 0;
    for (const json& d : ident["departures"])
      if (k++ < 5) md << "- " << md_cell(d.value("text", "")) << "\n";
  }
  if (ident.contains("comparisons")) {
    md << "\n| task | area between P(by t) curves, hand-written (s) | identified (s) | measured "
          "| hand-written | "
          "identified |\n|---|---|---|---|---|---|\n";
    for (const json& c : ident["comparisons"])
      md << "| " << md_cell(c.value("label", "")) << " | "
         << fmt(c["handwritten"].value("curve_area", 0.0)) << " | "
         << fmt(c["identified"].value("curve_area", 0.0)) << " | " << fmt(c.value("measured", 0.0))
         << " | " << fmt(c["handwritten"].value("prediction", 0.0)) << " | "
         << fmt(c["identified"].value("prediction", 0.0)) << " |\n";
  }
}

std::string report_markdown(const json& results, const json& config, const std::vector<Row>& rows,
                            bool identified) {
  std::ostringstream md;
  md_verdicts(md, results, rows, identified);
  md_rows_table(md, rows, identified);
  md << differences_markdown(results);
  md_curve_gaps(md, results);
  if (results.contains("identification")) md_identification(md, results["identification"]);
  md << "\nWorld: " << config.value("world", "") << "; scenario: " << results.value("scenario", "")
     << "\n";
  return md.str();
}

// Each point's wall time, from the run.json beside its results (results.json holds none, so that
// it depends on the configuration and seed only); a point without one shows none.
json with_wall_times(const fs::path& results_file, json results) {
  if (!results.contains("points") || !results["points"].is_array()) return results;
  const fs::path dir = results_file.parent_path();
  for (json& p : results["points"]) {
    if (!p.is_object() || p.contains("seconds")) continue;
    const std::string id = p.value("id", "");
    if (const auto s = recorded_seconds(id.empty() ? dir : dir / id)) p["seconds"] = *s;
  }
  return results;
}

void render_report(const fs::path& results_file, const json& recorded, const std::string& html_path,
                   const std::string& md_path) {
  const json results = with_wall_times(results_file, recorded);
  const std::vector<Row> rows = rows_of(results);
  std::vector<std::string> measures;
  bool identified = false;
  for (const Row& r : rows) {
    if (std::find(measures.begin(), measures.end(), r.measure) == measures.end())
      measures.push_back(r.measure);
    identified = identified || r.identified;
  }
  const json config = results.value("config", json::object());
  const std::string html = report_html(results, config, rows, measures, identified);
  const std::string md = report_markdown(results, config, rows, identified);
  // Both written once both are made and both can be: a value that fails half-way, or one path
  // that is a device (-o report.html --markdown /dev/full), leaves the old report whole.
  analysis::require_writable_file(html_path);
  analysis::require_writable_file(md_path);
  analysis::write_file_atomically(html_path, html);
  analysis::write_file_atomically(md_path, md);
}

}  // namespace

}  // namespace tasknet::runtime
