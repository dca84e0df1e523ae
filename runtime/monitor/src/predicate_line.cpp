#include "predicate_line.hpp"

#include <nlohmann/json.hpp>

namespace tasknet::runtime::monitor {

namespace {

// Collects the envelope's numbers and the changes' fields; anything unexpected fails the read.
class PredicateSax : public nlohmann::json_sax<nlohmann::json> {
 public:
  PredicateLine line;
  bool is_predicates = false;

  bool null() override { return depth_ != 3; }
  bool boolean(bool v) override {
    if (depth_ == 3 && key_ == "value") line.changes.back().value = v, has_value_ = true;
    return true;
  }
  bool number_integer(number_integer_t v) override { return number(static_cast<double>(v)); }
  bool number_unsigned(number_unsigned_t v) override {
    if (depth_ == 1 && key_ == "episode") line.episode = v;
    if (depth_ == 1 && key_ == "tick") line.tick = v;
    return number(static_cast<double>(v));
  }
  bool number_float(number_float_t v, const string_t&) override { return number(v); }
  bool string(string_t& v) override {
    if (depth_ == 1 && key_ == "ev") is_predicates = v == "predicates";
    if (depth_ == 3 && key_ == "name") line.changes.back().name = v, has_name_ = true;
    if (depth_ == 3 && key_ == "source") line.changes.back().source = v;
    return true;
  }
  bool binary(binary_t&) override { return false; }
  bool start_object(std::size_t) override {
    ++depth_;
    if (depth_ == 3) {
      if (!in_changes_) return false;
      line.changes.emplace_back();
      has_name_ = has_value_ = false;
    }
    return depth_ <= 3;
  }
  bool end_object() override {
    if (depth_ == 3 && !(has_name_ && has_value_)) return false;
    --depth_;
    return true;
  }
  bool start_array(std::size_t) override {
    if (depth_ != 1 || key_ != "changes") return false;
    in_changes_ = true;
    ++depth_;
    return true;
  }
  bool end_array() override {
    in_changes_ = false;
    --depth_;
    return true;
  }
  bool key(string_t& k) override {
    key_ = k;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

 private:
  bool number(double v) {
    if (depth_ == 1 && key_ == "t") line.t = v;
    return true;
  }
  int depth_ = 0;
  bool in_changes_ = false, has_name_ = false, has_value_ = false;
  std::string key_;
};

}  // namespace

std::optional<PredicateLine> read_predicate_line(const std::string& text) {
  PredicateSax sax;
  const bool read = nlohmann::json::sax_parse(text, &sax, nlohmann::json::input_format_t::json,
                                              /*strict=*/true, /*ignore_comments=*/false);
  if (!read || !sax.is_predicates) return std::nullopt;
  return std::move(sax.line);
}

}  // namespace tasknet::runtime::monitor
