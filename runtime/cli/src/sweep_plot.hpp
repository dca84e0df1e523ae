#pragma once
// The plot of an analysis sweep (tasknet analyse --set KEY=A:B:STEP --plot FILE.svg): one panel
// per measure or query, the swept value across, each panel scaled to its own values.

#include <optional>
#include <string>
#include <vector>

namespace tasknet::runtime::cli {

struct SweepPlot {
  std::string key;                  // the swept --set key, the x axis
  std::vector<std::string> values;  // its values as given (numbers are placed to scale)
  std::vector<std::string> columns;
  // cells[point][column]; unset where there is no finite value (no CTMC, an infinite mean time).
  std::vector<std::vector<std::optional<double>>> cells;
};

// A standalone SVG document (no script, no external reference).
std::string sweep_svg(const SweepPlot& plot);

}  // namespace tasknet::runtime::cli
