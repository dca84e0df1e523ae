#pragma once
// The monitor's one page: HTML, CSS and script in one document, the net's SVG inline, no request
// to anywhere but the monitor itself.

#include <nlohmann/json.hpp>
#include <string>

namespace tasknet::runtime::monitor {

// `config`: mode ("live" | "replay"), title, robots, the action places of each robot, steps
// (replay); `state`: what TeamView::to_json gives (with the table and, in replay, the step),
// shown before the first update arrives.
std::string page_html(const nlohmann::json& config, const std::string& svg,
                      const nlohmann::json& state);

}  // namespace tasknet::runtime::monitor
