#pragma once
// The pieces a simulation hands out when its paths are drawn elsewhere (SimulationOptions::
// remote), and their answers, as one-line texts. Numbers are written in hexadecimal floating
// point, so that an answer read back is the value computed, bit for bit: the merge then gives
// the answer of a simulation drawn here.
//
//   "paths 12"                  slice 12 of the transient paths (kSlicePaths paths)
//   "batch 3 0x1p+9 0x1p+10"    batch path 3, warmed up, then observed until each length
#include <cstdint>
#include <string>
#include <vector>

#include "plan.hpp"

namespace tasknet::analysis::statistical {

std::string path_piece(std::uint64_t slice);
std::string batch_piece(std::uint64_t batch, const std::vector<double>& lengths);

// A batch path's state when its piece ends.
struct BatchAnswer {
  double warm_up_time = 0;
  std::uint64_t events = 0;
  std::vector<double> slots;
  std::vector<Histogram> shares;
};

// A piece that stopped the paths (SimulationStop) answers with its message instead.
struct PieceError {
  std::string message;
  bool needs_horizon = false;
};

std::string encode(const Accumulator& a);
std::string encode(const BatchAnswer& a);
std::string encode(const PieceError& e);

// Throws std::runtime_error on a text that is not such an answer (a damaged file).
bool is_error(const std::string& answer);
PieceError decode_error(const std::string& answer);
Accumulator decode_accumulator(const std::string& answer);
BatchAnswer decode_batch(const std::string& answer);

}  // namespace tasknet::analysis::statistical
