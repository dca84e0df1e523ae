#include "pieces.hpp"

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace tasknet::analysis::statistical {

namespace {

std::string hex(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%a", v);
  return text;
}

// Reads the words of an answer in order; any shortfall or stray word is a damaged answer.
class Words {
 public:
  Words(const std::string& text, const std::string& kind) : in_(text), kind_(kind) {
    if (word() != kind) fail();
  }
  std::string word() {
    std::string w;
    if (!(in_ >> w)) fail();
    return w;
  }
  double number() {
    const std::string w = word();
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end != w.c_str() + w.size()) fail();
    return v;
  }
  std::uint64_t count() {
    const std::string w = word();
    char* end = nullptr;
    const unsigned long long v = std::strtoull(w.c_str(), &end, 10);
    if (w.empty() || end != w.c_str() + w.size()) fail();
    return v;
  }
  std::string rest() {
    std::string r;
    std::getline(in_ >> std::ws, r);
    return r;
  }
  void end() {
    std::string w;
    if (in_ >> w) fail();
  }

 private:
  [[noreturn]] void fail() const {
    throw std::runtime_error("not a '" + kind_ + "' answer of a simulation piece");
  }
  std::istringstream in_;
  std::string kind_;
};

void write_histograms(std::ostringstream& s, const std::vector<Histogram>& hs) {
  s << " " << hs.size();
  for (const Histogram& h : hs) {
    s << " " << h.size();
    for (const auto& [k, w] : h) s << " " << k << " " << hex(w);
  }
}

std::vector<Histogram> read_histograms(Words& w) {
  std::vector<Histogram> hs(w.count());
  for (Histogram& h : hs)
    for (std::uint64_t n = w.count(); n > 0; --n) {
      const long long k = std::stoll(w.word());
      h[k] = w.number();
    }
  return hs;
}

}  // namespace

std::string path_piece(std::uint64_t slice) {
  return "paths " + std::to_string(slice);
}

std::string batch_piece(std::uint64_t batch, const std::vector<double>& lengths) {
  std::string text = "batch " + std::to_string(batch);
  for (double l : lengths) text += " " + hex(l);
  return text;
}

std::string encode(const Accumulator& a) {
  std::ostringstream s;
  s << "tallies " << a.paths << " " << a.events << " " << a.tallies.size();
  for (const Tally& t : a.tallies)
    s << " " << hex(t.n) << " " << hex(t.sum) << " " << hex(t.sum_squares) << " " << t.undecided
      << " " << t.never;
  write_histograms(s, a.histograms);
  return s.str();
}

std::string encode(const BatchAnswer& a) {
  std::ostringstream s;
  s << "batch " << hex(a.warm_up_time) << " " << a.events << " " << a.slots.size();
  for (double v : a.slots) s << " " << hex(v);
  write_histograms(s, a.shares);
  return s.str();
}

std::string encode(const PieceError& e) {
  std::string message = e.message;
  for (char& c : message)
    if (c == '\n') c = ' ';
  return std::string("stop ") + (e.needs_horizon ? "1 " : "0 ") + message;
}

bool is_error(const std::string& answer) {
  return answer.rfind("stop ", 0) == 0;
}

PieceError decode_error(const std::string& answer) {
  Words w(answer, "stop");
  PieceError e;
  e.needs_horizon = w.count() == 1;
  e.message = w.rest();
  return e;
}

Accumulator decode_accumulator(const std::string& answer) {
  Words w(answer, "tallies");
  Accumulator a;
  a.paths = w.count();
  a.events = w.count();
  a.tallies.resize(w.count());
  for (Tally& t : a.tallies) {
    t.n = w.number();
    t.sum = w.number();
    t.sum_squares = w.number();
    t.undecided = w.count();
    t.never = w.count();
  }
  a.histograms = read_histograms(w);
  w.end();
  return a;
}

BatchAnswer decode_batch(const std::string& answer) {
  Words w(answer, "batch");
  BatchAnswer a;
  a.warm_up_time = w.number();
  a.events = w.count();
  a.slots.resize(w.count());
  for (double& v : a.slots) v = w.number();
  a.shares = read_histograms(w);
  w.end();
  return a;
}

}  // namespace tasknet::analysis::statistical
