// The identification section of the report (results.json written by tasknet identify).
#include <algorithm>
#include <functional>
#include <sstream>

#include "report_parts.hpp"
#include "tasknet/launch/launch.hpp"

namespace tasknet::runtime {

using nlohmann::json;

namespace {

// Fig. 7.5a: distinct state changes against all state changes, per action, over the episodes.
std::string coverage_svg(const json& actions) {
  const int w = 520, h = 280, left = 50, right = 190, top = 15, bottom = 40;
  const double pw = w - left - right, ph = h - top - bottom;
  double xmax = 1, ymax = 1;
  for (const json& a : actions)
    for (const json& c : a["coverage"]) {
      xmax = std::max(xmax, c[2].get<double>());
      ymax = std::max(ymax, c[3].get<double>());
    }
  static const char* kColours[] = {"#2f6fdf", "#d9730d", "#17803d", "#8e44ad",
                                   "#c62828", "#555555", "#b8860b"};
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h
    << "' role='img' aria-label='coverage'><rect x='" << left << "' y='" << top << "' width='" << pw
    << "' height='" << ph << "' fill='#fafafa' stroke='#ccc'/>";
  s << "<text x='" << left - 6 << "' y='" << top + 8 << "' font-size='10' text-anchor='end'>"
    << ymax << "</text>"
    << "<text x='" << left + pw << "' y='" << h - 22 << "' font-size='10' text-anchor='end'>"
    << xmax << " changes</text><text x='" << left << "' y='" << h - 22
    << "' font-size='10'>0</text>";
  std::size_t i = 0;
  for (const json& a : actions) {
    const char* colour = kColours[i % 7];
    s << "<polyline class='coverage-curve' fill='none' stroke='" << colour
      << "' stroke-width='2' points='" << left << "," << top + ph << " ";
    for (const json& c : a["coverage"])
      s << left + pw * c[2].get<double>() / xmax << ","
        << top + ph * (1 - c[3].get<double>() / ymax) << " ";
    s << "'/><text x='" << left + pw + 8 << "' y='" << top + 14 + 16 * i
      << "' font-size='11' fill='" << colour << "'>" << esc(a.value("name", "")) << "</text>";
    ++i;
  }
  s << "<text x='" << left << "' y='" << h - 6
    << "' font-size='11'>distinct changes (up) against all changes (right)</text></svg>";
  return s.str();
}

// Measured P(by t) against the hand-written and the identified models' predictions.
std::string comparison_curve_svg(const json& c) {
  return curves_svg(
      c["times"], c.value("shown", std::size_t{0}),
      {{&c["measured_curve"], "measured-curve", "#d9730d", "measured", true},
       {&c["handwritten"]["curve"], "handwritten-curve", "#888888", "hand-written models"},
       {&c["identified"]["curve"], "identified-curve", "#2f6fdf", "identified models"}},
      "identified and hand-written predictions", 560, 280);
}

std::string list_text(const json& items) {
  std::string out;
  for (const json& i : items) out += (out.empty() ? "" : ", ") + i.get<std::string>();
  return out;
}

std::string actions_table(const json& id) {
  std::ostringstream h;
  h << "<table id='identified-actions'><tr><th>robot</th><th>action</th><th>runs</th><th>state "
       "changes</th>"
       "<th>distinct changes</th><th>states seen</th><th>states filled (from a seen state / "
       "hand-written)</th><th>phase-type stays</th><th>pooled</th></tr>";
  for (const json& a : id["actions"])
    h << "<tr><td>" << esc(a.value("robot", "")) << "</td><td>" << esc(a.value("name", ""))
      << "</td><td>" << a.value("selections", 0) << "</td><td>" << a.value("fired", 0)
      << "</td><td>" << a.value("distinct", 0) << "</td><td>" << a.value("states", 0) << "</td><td>"
      << a.value("kept_states", 0) << " (" << a.value("kept_from_seen", 0) << " / "
      << a.value("kept_from_handwritten", 0) << ")</td><td>" << a.value("chains", 0) << "</td><td>"
      << esc(a.value("pooled", "").empty() ? "—"
                                           : "with the other instances of " + a.value("pooled", ""))
      << "</td></tr>";
  h << "</table>";
  return h.str();
}

// Every identified event: its rate with the interval, beside the hand-written rate of the
// transition it corresponds to (or none: the hand-written model does not have it).
std::string rates_table(const json& id) {
  std::ostringstream h;
  const double confidence = object_at(id, "options").value("confidence", 0.95);
  h << "<h3>Rates</h3><p class='note'>Each event of each action: how often it happened, over how "
       "long its first state "
       "was seen while the action ran (simulated seconds), the rate (occurrences / exposure) with "
       "its exact "
    << fmt(100 * confidence, 0)
    << " % Poisson interval, and the rate of the hand-written transition that makes the same "
       "change from that state.</p>"
       "<table id='identified-rates'><tr><th>action</th><th>change</th><th>count</th><th>exposure "
       "(s)</th>"
       "<th>rate (1/s)</th><th>interval</th><th>hand-written</th></tr>";
  for (const json& a : id["actions"])
    for (const json& e : a.value("events", json::array())) {
      const json hw = e.value("handwritten", json());
      h << "<tr><td>" << esc(a.value("name", "")) << "</td><td>" << esc(list_text(e["to"]))
        << "</td><td>" << e.value("count", 0) << "</td><td>" << fmt(e.value("exposure", 0.0), 1)
        << "</td><td>" << fmt(e.value("rate", 0.0)) << "</td><td>["
        << fmt(e["interval"][0].get<double>()) << ", " << fmt(e["interval"][1].get<double>())
        << "]</td><td>"
        << (hw.is_object()
                ? fmt(hw.value("rate", 0.0)) + " (" + esc(list_text(hw["transitions"])) + ")"
                : std::string("none: not in the hand-written model"))
        << "</td></tr>";
    }
  h << "</table>";
  return h.str();
}

std::string stays_table(const json& id) {
  std::ostringstream h;
  h << "<h3>How long the stays last</h3><p class='note'>Per state with completed stays: the mean "
       "and the squared "
       "coefficient of variation c² of its stays (Kaplan–Meier, stays cut short by others "
       "counted), and the duration "
       "written into the model — exponential, a chain of stages (Erlang or hypo-exponential with "
       "the same mean and c²), "
       "or two chains chosen by weight when the stays fall into two groups.</p><table "
       "id='identified-stays'><tr>"
       "<th>action</th><th>state (true predicates)</th><th>completed</th><th>cut</th><th>mean "
       "(s)</th><th>c²</th>"
       "<th>model</th></tr>";
  for (const json& a : id["actions"])
    for (const json& s : a.value("stays", json::array())) {
      std::string model = "exponential";
      const json fit = s.value("fit", json::array());
      if (fit.size() == 1) model = std::to_string(fit[0]["rates"].size()) + " stages";
      if (fit.size() > 1) {
        model = "";
        for (const json& b : fit)
          model += (model.empty() ? "" : " or ") + std::to_string(b["rates"].size()) +
                   " stages (weight " + fmt(b.value("weight", 0.0), 2) + ")";
      }
      h << "<tr><td>" << esc(a.value("name", "")) << "</td><td>" << esc(list_text(s["true"]))
        << "</td><td>" << s.value("completed", 0) << "</td><td>" << s.value("censored", 0)
        << "</td><td>" << fmt(s.value("mean", 0.0), 2) << "</td><td>" << fmt(s.value("scv", 0.0), 3)
        << "</td><td>" << esc(model) << "</td></tr>";
    }
  h << "</table>";
  return h.str();
}

// A table of likelihood-ratio tests, one row per template: G, degrees of freedom, p and what was
// decided (`decision`), or "nothing to compare" where the test had no degree of freedom;
// `instances`: with a column naming the template's instances.
void test_table(std::ostringstream& h, const json& tests, const std::string& table_id,
                bool instances, const std::function<std::string(const json&)>& decision) {
  h << "<table id='" << table_id << "'><tr><th>template</th>"
    << (instances ? "<th>instances</th>" : "")
    << "<th>G</th><th>degrees of freedom</th><th>p</th><th>decision</th></tr>";
  for (const json& t : tests) {
    h << "<tr><td>" << esc(t.value("model", "")) << "</td>";
    if (instances) h << "<td>" << esc(list_text(t["instances"])) << "</td>";
    h << "<td>" << fmt(t.value("statistic", 0.0), 2) << "</td><td>" << t.value("degrees", 0)
      << "</td><td>" << fmt(t.value("p_value", 1.0), 3) << "</td><td>"
      << (t.value("degrees", 0) == 0 ? "nothing to compare" : decision(t)) << "</td></tr>";
  }
  h << "</table>";
}

std::string pooling_and_channel(const json& id) {
  std::ostringstream h;
  const json pooling = id.value("pooling", json::array());
  if (!pooling.empty()) {
    h << "<h3>Template instances</h3><p class='note'>Robots made from one template share their "
         "rates unless a "
         "likelihood-ratio test of equal Poisson rates (per event seen by more than one of them, "
         "χ² at the "
      << fmt(100 * object_at(id, "options").value("pooling_level", 0.01), 0)
      << " % level) rejects it.</p>";
    test_table(h, pooling, "pooling", true,
               [](const json& t) { return t.value("pooled", false) ? "pooled" : "kept apart"; });
  }
  const json contests = id.value("contests", json::array());
  if (!contests.empty()) {
    h << "<h3>Contests</h3><p class='note'>An action of a template may go differently while "
         "another robot runs the same template's action (two robots catching the ball at once). "
         "Its states then say whether one does, where a likelihood-ratio test of equal Poisson "
         "rates alone and contested (per event seen both ways, χ² at the "
      << fmt(100 * object_at(id, "options").value("contest_level", 0.01), 0)
      << " % level) rejects equal rates.</p>";
    test_table(h, contests, "contests", false, [](const json& t) {
      return t.value("contested", false) ? "rates depend on the contest" : "same rates";
    });
  }
  const json companions = id.value("companions", json::array());
  if (!companions.empty()) {
    h << "<h3>Companions</h3><p class='note'>An action about a teammate's predicates may go "
         "differently with what the teammate does or where it is (the receiver's catch while the "
         "kicker dribbles away). Chosen forward, at most two per action: the teammate's action or "
         "predicate with the smallest p-value of a likelihood-ratio test of equal Poisson rates "
         "with and without it (per event seen both ways), kept where p is below "
      << fmt(100 * object_at(id, "options").value("companion_level", 0.01), 0)
      << " % divided by the number tried.</p><table id='companions'><tr><th>action</th>"
         "<th>companion</th><th>tried</th><th>G</th><th>degrees of freedom</th><th>p</th>"
         "<th>decision</th></tr>";
    for (const json& t : companions) {
      const double p = t.value("p_value", 1.0);
      h << "<tr><td>" << esc(t.value("action", "")) << "</td><td>" << esc(t.value("companion", ""))
        << (t.value("kind", "") == "predicate" ? " (predicate)" : "") << "</td><td>"
        << t.value("tried", 0) << "</td><td>" << fmt(t.value("statistic", 0.0), 2) << "</td><td>"
        << t.value("degrees", 0) << "</td><td>" << (p < 0.001 ? "&lt; 0.001" : fmt(p, 3))
        << "</td><td>"
        << (t.value("degrees", 0) == 0  ? "nothing to compare"
            : t.value("adopted", false) ? "rates depend on it"
                                        : "same rates")
        << "</td></tr>";
    }
    h << "</table>";
  }
  const json channel = id.value("channel", json::array());
  if (!channel.empty()) {
    h << "<h3>The channel</h3><p class='note'>Communication actions are not identified: the "
         "channel is what "
         "experiments vary. What the robots saw of it in each recorded run, against the run's "
         "communication model "
         "(99 % intervals).</p><table "
         "id='channel'><tr><th>run</th><th>message</th><th>sent</th><th>dropped</th>"
         "<th>model loss</th><th>mean delay (s)</th><th>model delay (s)</th><th>agrees</th></tr>";
    for (const json& run : channel)
      for (const json& m : run.value("messages", json::array()))
        h << "<tr><td>" << esc(run.value("run", "")) << "</td><td>" << esc(m.value("message", ""))
          << "</td><td>" << m.value("sent", 0) << "</td><td>" << fmt(m.value("loss", 0.0)) << " ["
          << fmt(m["loss_interval"][0].get<double>()) << ", "
          << fmt(m["loss_interval"][1].get<double>()) << "]</td><td>"
          << fmt(m.value("model_loss", 0.0)) << "</td><td>" << fmt(m.value("mean_delay", 0.0))
          << "</td><td>" << fmt(m.value("model_delay", 0.0)) << "</td><td class='"
          << (m.value("agrees", false) ? "inside'>yes" : "outside'>no: the model does not fit")
          << "</td></tr>";
    h << "</table>";
  }
  return h.str();
}

std::string comparisons(const json& id) {
  const json list = id.value("comparisons", json::array());
  if (list.empty()) return "";
  std::ostringstream h;
  const json& first = list[0];
  h << "<h3>Identified against hand-written models</h3><p>Fresh runs of the task ("
    << first.value("episodes", 0)
    << " episodes per variant, seeds the recording never used) against the analysis of the same "
       "task with either set "
       "of models. The area between the predicted and the measured P(<code>"
    << esc(first.value("measure", "")) << "</code> by t) over [0, "
    << fmt(first.value("max_time", 0.0), 0)
    << " s] is in seconds (the Wasserstein distance of the two times to the outcome); smaller is "
       "closer.</p>";
  h << "<table id='identification-comparison'><tr><th>task</th><th>models</th><th>probability by "
       "max_time</th>"
       "<th>measured</th><th>area between curves (s)</th><th>largest "
       "difference</th><th>states</th></tr>";
  for (const json& c : list)
    for (const char* k : {"handwritten", "identified"}) {
      const json& e = c[k];
      h << "<tr><td>" << esc(c.value("label", "")) << "</td><td>"
        << (std::string(k) == "identified" ? "identified" : "hand-written") << "</td><td>"
        << fmt(e.value("prediction", 0.0)) << "</td><td>" << fmt(c.value("measured", 0.0))
        << "</td><td>" << fmt(e.value("curve_area", 0.0)) << "</td><td>"
        << fmt(e.value("curve_largest", 0.0)) << "</td><td>" << e.value("states", 0)
        << "</td></tr>";
    }
  h << "</table><div class='curves'>";
  for (const json& c : list)
    h << "<figure>" << comparison_curve_svg(c) << "<figcaption>" << esc(c.value("label", ""))
      << ": P(" << esc(c.value("measure", ""))
      << " by t), measured share of the fresh episodes (orange), hand-written (grey) "
      << "and identified (blue) models (Fig. 7.9).</figcaption></figure>";
  h << "</div>";
  return h.str();
}

}  // namespace

std::string identification_section(const json& id) {
  std::ostringstream h;
  const bool team = id.value("team", false);
  h << "<h2 id='identification'>Identification (thesis ch. 7)</h2><p>The action models were "
       "identified from "
    << id.value("episodes", 0) << " episodes (" << fmt(id.value("seconds", 0.0), 0)
    << " simulated seconds) "
    << (team ? "of the team running its plan on the ODE field, robot by robot: each robot's trace "
               "says which of its "
               "actions ran and what changed; a change is the doing of the robot whose "
               "hand-written transition explains "
               "it, else of the robot it is about, else of the robot whose running action is about "
               "it. "
             : "of the data collection experiment on the ODE field: one action at a time, chosen "
               "at random among those "
               "whose running-conditions hold, less-chosen actions more often (§7.1). ")
    << "An event's rate is how often it happened divided by the time spent in its first state "
       "while that action ran "
       "(§7.2); the environment's own changes are part of the action models, as in the thesis.</p>";
  const json departures = id.value("departures", json::array());
  if (!departures.empty()) {
    h << "<h3>Where the hand-written models depart most</h3><ul id='departures'>";
    std::size_t k = 0;
    for (const json& d : departures)
      if (k++ < 6) h << "<li>" << esc(d.value("text", "")) << "</li>";
    h << "</ul>";
  }
  h << actions_table(id) << "<figure>" << coverage_svg(id["actions"])
    << "<figcaption>Coverage (Fig. 7.5a): a curve still rising means changes not seen "
       "yet.</figcaption></figure>"
    << rates_table(id) << stays_table(id) << pooling_and_channel(id) << comparisons(id);
  return h.str();
}

}  // namespace tasknet::runtime
