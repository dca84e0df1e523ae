#include "tasknet/analysis/measures.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>

#include "tasknet/core/text.hpp"

namespace tasknet::analysis {

struct Expression::Node {
  enum class Op {
    kNumber,
    kCount,
    kNot,
    kAnd,
    kOr,
    kLess,
    kLessEq,
    kGreater,
    kGreaterEq,
    kEqual,
    kNotEqual,
    kAdd,
    kSub,
    kMul,
    kNeg
  };
  Op op;
  double number = 0;
  std::vector<PlaceIndex>
      places;  // a count sums these (§5.1: an action is all places of its label)
  std::shared_ptr<const Node> a, b;
  bool condition = false;
};

namespace {

using Node = Expression::Node;
using NodePtr = std::shared_ptr<const Node>;

NodePtr make(Node::Op op, NodePtr a = nullptr, NodePtr b = nullptr) {
  auto n = std::make_shared<Node>();
  n->op = op;
  n->a = std::move(a);
  n->b = std::move(b);
  switch (op) {
    case Node::Op::kNot:
    case Node::Op::kAnd:
    case Node::Op::kOr:
    case Node::Op::kLess:
    case Node::Op::kLessEq:
    case Node::Op::kGreater:
    case Node::Op::kGreaterEq:
    case Node::Op::kEqual:
    case Node::Op::kNotEqual:
      n->condition = true;
      break;
    default:
      break;
  }
  return n;
}

// Resolves a name to places: a place id (exactly that place); otherwise every place with that
// label (action, task and memory places are distinct per model instance, so one label may name
// several places and a count is their sum, as in §5.1); a predicate may be named without its
// prefix ("SeeBall" for "p.SeeBall").
std::vector<PlaceIndex> resolve_places(const Net& net, std::string_view name) {
  if (auto p = net.find_place(name)) return {*p};
  std::vector<PlaceIndex> matches;
  const PlaceLabel wanted = parse_place_label(name);
  for (PlaceIndex p = 0; p < net.place_count(); ++p) {
    const Place& place = net.place(p);
    const PlaceLabel& have = place.parsed;
    if (place.label == name) {
      matches.push_back(p);
    } else if (wanted.kind != PlaceKind::kMemory) {
      if (have.kind == wanted.kind && have.merge_key() == wanted.merge_key()) matches.push_back(p);
    } else if (have.kind == PlaceKind::kPredicate &&
               (have.negated ? "NOT_" + have.name : have.name) == name) {
      matches.push_back(p);
    }
  }
  return matches;
}

// What an expression may call a place: its id, its label, a predicate's name.
std::vector<std::string> place_names(const Net& net) {
  std::vector<std::string> out;
  for (PlaceIndex p = 0; p < net.place_count(); ++p) {
    const Place& place = net.place(p);
    out.push_back(place.id);
    if (!place.label.empty()) out.push_back(place.label);
    if (place.parsed.kind == PlaceKind::kPredicate)
      out.push_back(place.parsed.negated ? "NOT_" + place.parsed.name : place.parsed.name);
  }
  return out;
}

class Parser {
 public:
  Parser(std::string_view text, const Net& net, const SourceLocation& where)
      : text_(text), net_(net), where_(where) {}

  NodePtr parse() {
    NodePtr e = parse_or();
    skip_space();
    if (pos_ != text_.size()) fail("unexpected '" + std::string(text_.substr(pos_, 1)) + "'");
    return e;
  }

 private:
  // Nesting and size are bounded so that parsing, evaluating and freeing the tree stay far from
  // the stack's limit whatever the input (10,000 parentheses or 100,000 '!' would overflow it).
  static constexpr int kMaxNesting = 200;
  static constexpr int kMaxTerms = 10000;

  class Nesting {
   public:
    explicit Nesting(Parser& parser) : parser_(parser) {
      if (++parser_.nesting_ > kMaxNesting)
        parser_.fail("nested more than " + std::to_string(kMaxNesting) + " levels deep");
    }
    ~Nesting() { --parser_.nesting_; }
    Nesting(const Nesting&) = delete;
    Nesting& operator=(const Nesting&) = delete;

   private:
    Parser& parser_;
  };

  [[noreturn]] void fail(const std::string& what) const {
    const std::string shown =
        text_.size() <= 80 ? std::string(text_) : std::string(text_.substr(0, 77)) + "...";
    throw InputError(where_, "in expression '" + shown + "' at column " + std::to_string(pos_ + 1) +
                                 ": " + what);
  }
  void skip_space() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  bool accept(std::string_view token) {
    skip_space();
    if (text_.substr(pos_, token.size()) == token) {
      pos_ += token.size();
      return true;
    }
    return false;
  }
  void need_condition(const NodePtr& n, const char* op) const {
    if (!n->condition)
      fail(std::string("'") + op + "' needs conditions on both sides, not numbers");
  }
  void need_number(const NodePtr& n, const char* op) const {
    if (n->condition) fail(std::string("'") + op + "' needs numbers on both sides, not conditions");
  }

  NodePtr parse_or() {
    NodePtr left = parse_and();
    // PRISM's single '|' and '&' mean the same: a property copied from PRISM reads as written.
    while (accept("||") || accept("|")) {
      NodePtr right = parse_and();
      need_condition(left, "||");
      need_condition(right, "||");
      left = make(Node::Op::kOr, left, right);
    }
    return left;
  }
  NodePtr parse_and() {
    NodePtr left = parse_not();
    while (accept("&&") || accept("&")) {
      NodePtr right = parse_not();
      need_condition(left, "&&");
      need_condition(right, "&&");
      left = make(Node::Op::kAnd, left, right);
    }
    return left;
  }
  NodePtr parse_not() {
    skip_space();
    if (pos_ < text_.size() && text_[pos_] == '!' && text_.substr(pos_, 2) != "!=") {
      ++pos_;
      const Nesting nested(*this);
      NodePtr inner = parse_not();
      if (!inner->condition) fail("'!' needs a condition, not a number");
      return make(Node::Op::kNot, inner);
    }
    return parse_comparison();
  }
  NodePtr parse_comparison() {
    NodePtr left = parse_sum();
    static const std::pair<const char*, Node::Op> ops[] = {
        {"<=", Node::Op::kLessEq},   {">=", Node::Op::kGreaterEq}, {"==", Node::Op::kEqual},
        {"!=", Node::Op::kNotEqual}, {"<", Node::Op::kLess},       {">", Node::Op::kGreater},
        {"=", Node::Op::kEqual}};
    for (const auto& [token, op] : ops) {
      if (accept(token)) {
        NodePtr right = parse_sum();
        need_number(left, token);
        need_number(right, token);
        return make(op, left, right);
      }
    }
    return left;
  }
  NodePtr parse_sum() {
    NodePtr left = parse_product();
    for (;;) {
      if (accept("+")) {
        NodePtr right = parse_product();
        need_number(left, "+");
        need_number(right, "+");
        left = make(Node::Op::kAdd, left, right);
      } else if (accept("-")) {
        NodePtr right = parse_product();
        need_number(left, "-");
        need_number(right, "-");
        left = make(Node::Op::kSub, left, right);
      } else {
        return left;
      }
    }
  }
  NodePtr parse_product() {
    NodePtr left = parse_unary();
    while (accept("*")) {
      NodePtr right = parse_unary();
      need_number(left, "*");
      need_number(right, "*");
      left = make(Node::Op::kMul, left, right);
    }
    return left;
  }
  NodePtr parse_unary() {
    if (accept("-")) {
      const Nesting nested(*this);
      NodePtr inner = parse_unary();
      need_number(inner, "-");
      return make(Node::Op::kNeg, inner);
    }
    return parse_atom();
  }
  std::string identifier() {
    skip_space();
    if (pos_ < text_.size() && (text_[pos_] == '"' || text_[pos_] == '\'')) {
      const char quote = text_[pos_++];
      const std::size_t end = text_.find(quote, pos_);
      if (end == std::string_view::npos) fail("unterminated quoted place name");
      std::string name(text_.substr(pos_, end - pos_));
      pos_ = end + 1;
      return name;
    }
    const std::size_t start = pos_;
    while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) ||
                                   text_[pos_] == '_' || text_[pos_] == '.' || text_[pos_] == ':'))
      ++pos_;
    if (start == pos_) fail("expected a place name");
    return std::string(text_.substr(start, pos_ - start));
  }
  NodePtr place_node(const std::string& name, std::size_t at) {
    auto places = resolve_places(net_, name);
    if (places.empty()) {
      pos_ = at;
      const std::string near = nearest_name(name, place_names(net_));
      fail("unknown place '" + name + "'" + (near.empty() ? "" : " (did you mean " + near + "?)"));
    }
    auto n = std::make_shared<Node>();
    n->op = Node::Op::kCount;
    n->places = std::move(places);
    return n;
  }
  NodePtr parse_atom() {
    skip_space();
    if (pos_ >= text_.size()) fail("unexpected end of expression");
    const char c = text_[pos_];
    if (++terms_ > kMaxTerms)
      fail("more than " + std::to_string(kMaxTerms) + " terms; split the measure");
    if (c == '(') {
      ++pos_;
      const Nesting nested(*this);
      NodePtr inner = parse_or();
      if (!accept(")")) fail("expected ')'");
      return inner;
    }
    if (c == '#') {
      ++pos_;
      const std::size_t at = pos_;
      return place_node(identifier(), at);
    }
    if (std::isdigit(static_cast<unsigned char>(c))) {
      const std::size_t start = pos_;
      while (pos_ < text_.size() &&
             (std::isdigit(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '.' ||
              text_[pos_] == 'e' || text_[pos_] == 'E'))
        ++pos_;
      auto value = parse_double(text_.substr(start, pos_ - start));
      if (!value) fail("malformed number");
      auto n = std::make_shared<Node>();
      n->op = Node::Op::kNumber;
      n->number = *value;
      return n;
    }
    const std::size_t at = pos_;
    const std::string name = identifier();
    if (name == "true" || name == "false") {
      auto n = std::make_shared<Node>();
      n->op = Node::Op::kNumber;
      n->number = name == "true" ? 1 : 0;
      n->condition = true;
      return n;
    }
    // A bare name is the condition "the place is marked".
    NodePtr count = place_node(name, at);
    auto zero = std::make_shared<Node>();
    zero->op = Node::Op::kNumber;
    return make(Node::Op::kGreater, count, zero);
  }

  std::string_view text_;
  const Net& net_;
  const SourceLocation& where_;
  std::size_t pos_ = 0;
  int nesting_ = 0;
  int terms_ = 0;
};

double eval(const Node& n, const Tokens* m) {
  switch (n.op) {
    case Node::Op::kNumber:
      return n.number;
    case Node::Op::kCount: {
      double sum = 0;
      for (PlaceIndex p : n.places) sum += m[p];
      return sum;
    }
    case Node::Op::kNot:
      return eval(*n.a, m) != 0 ? 0.0 : 1.0;
    case Node::Op::kAnd:
      return (eval(*n.a, m) != 0 && eval(*n.b, m) != 0) ? 1.0 : 0.0;
    case Node::Op::kOr:
      return (eval(*n.a, m) != 0 || eval(*n.b, m) != 0) ? 1.0 : 0.0;
    case Node::Op::kLess:
      return eval(*n.a, m) < eval(*n.b, m) ? 1.0 : 0.0;
    case Node::Op::kLessEq:
      return eval(*n.a, m) <= eval(*n.b, m) ? 1.0 : 0.0;
    case Node::Op::kGreater:
      return eval(*n.a, m) > eval(*n.b, m) ? 1.0 : 0.0;
    case Node::Op::kGreaterEq:
      return eval(*n.a, m) >= eval(*n.b, m) ? 1.0 : 0.0;
    case Node::Op::kEqual:
      return eval(*n.a, m) == eval(*n.b, m) ? 1.0 : 0.0;
    case Node::Op::kNotEqual:
      return eval(*n.a, m) != eval(*n.b, m) ? 1.0 : 0.0;
    case Node::Op::kAdd:
      return eval(*n.a, m) + eval(*n.b, m);
    case Node::Op::kSub:
      return eval(*n.a, m) - eval(*n.b, m);
    case Node::Op::kMul:
      return eval(*n.a, m) * eval(*n.b, m);
    case Node::Op::kNeg:
      return -eval(*n.a, m);
  }
  return 0;
}

bool bracketed(std::string_view text, std::string_view open, char close, std::string_view& inner) {
  text = trim(text);
  if (text.size() < open.size() + 1 || text.substr(0, open.size()) != open || text.back() != close)
    return false;
  inner = text.substr(open.size(), text.size() - open.size() - 1);
  return true;
}

}  // namespace

Expression Expression::parse(std::string_view text, const Net& net, const SourceLocation& where) {
  Expression e;
  e.text_ = std::string(trim(text));
  if (e.text_.empty()) throw InputError(where, "empty expression");
  e.root_ = Parser(e.text_, net, where).parse();
  return e;
}

double Expression::evaluate(const Tokens* marking) const {
  return eval(*root_, marking);
}
bool Expression::is_condition() const {
  return root_->condition;
}

namespace {
void collect_places(const Node& n, std::set<PlaceIndex>& out) {
  out.insert(n.places.begin(), n.places.end());
  if (n.a) collect_places(*n.a, out);
  if (n.b) collect_places(*n.b, out);
}
}  // namespace

std::vector<PlaceIndex> Expression::places() const {
  std::set<PlaceIndex> out;
  collect_places(*root_, out);
  return {out.begin(), out.end()};
}

namespace {

bool commutes(Node::Op op) {
  switch (op) {
    case Node::Op::kAnd:
    case Node::Op::kOr:
    case Node::Op::kAdd:
    case Node::Op::kMul:
    case Node::Op::kEqual:
    case Node::Op::kNotEqual:
      return true;
    default:
      return false;
  }
}

// The operands of a chain of one associative operator (a + (b + c) and (a + b) + c alike).
void operands(const Node& n, Node::Op op, std::vector<const Node*>& out) {
  const bool associative = op != Node::Op::kEqual && op != Node::Op::kNotEqual;
  for (const Node* side : {n.a.get(), n.b.get()}) {
    if (associative && side->op == op)
      operands(*side, op, out);
    else
      out.push_back(side);
  }
}

std::string key_of(const Node& n, std::span<const PlaceIndex> map) {
  const std::string op = std::to_string(static_cast<int>(n.op)) + (n.condition ? "c" : "");
  switch (n.op) {
    case Node::Op::kNumber: {
      char text[32];
      std::snprintf(text, sizeof text, "%.17g", n.number);
      return "n" + std::string(text);
    }
    case Node::Op::kCount: {
      std::vector<PlaceIndex> places = n.places;
      if (!map.empty())
        for (PlaceIndex& p : places) p = map[p];
      std::sort(places.begin(), places.end());
      std::string key = "#" + op + "[";
      for (PlaceIndex p : places) key += std::to_string(p) + ",";
      return key + "]";
    }
    case Node::Op::kNot:
    case Node::Op::kNeg:
      return op + "(" + key_of(*n.a, map) + ")";
    default:
      break;
  }
  std::vector<std::string> keys;
  if (commutes(n.op)) {
    std::vector<const Node*> parts;
    operands(n, n.op, parts);
    for (const Node* part : parts) keys.push_back(key_of(*part, map));
    std::sort(keys.begin(), keys.end());
  } else {
    keys = {key_of(*n.a, map), key_of(*n.b, map)};
  }
  std::string key = op + "(";
  for (const std::string& k : keys) key += k + ";";
  return key + ")";
}

}  // namespace

std::string Expression::structure_key(std::span<const PlaceIndex> place_map) const {
  return key_of(*root_, place_map);
}

Measure parse_measure(std::string_view name, std::string_view definition, const Net& net,
                      const SourceLocation& where) {
  Measure m;
  m.name = std::string(trim(name));
  m.definition = std::string(trim(definition));
  if (m.name.empty()) throw InputError(where, "a measure needs a name: NAME=DEFINITION");
  std::string_view inner;
  if (bracketed(definition, "E[", ']', inner)) {
    m.kind = MeasureKind::kExpectation;
    m.expression = Expression::parse(inner, net, where);
  } else if (bracketed(definition, "D[", ']', inner)) {
    m.kind = MeasureKind::kDistribution;
    m.expression = Expression::parse(inner, net, where);
    if (m.expression->is_condition())
      throw InputError(
          where, "measure '" + m.name + "': D[...] needs a count such as #p, not a condition");
  } else if (bracketed(definition, "T(", ')', inner)) {
    m.kind = MeasureKind::kThroughput;
    auto t = net.find_transition(trim(inner));
    if (!t)
      throw InputError(
          where, "measure '" + m.name + "': unknown transition '" + std::string(trim(inner)) + "'");
    m.transition = *t;
  } else {
    m.kind = MeasureKind::kProbability;
    m.expression = Expression::parse(definition, net, where);
    if (!m.expression->is_condition())
      throw InputError(where, "measure '" + m.name + "' is a number, not a condition; write E[" +
                                  m.definition + "] for its expected value");
  }
  return m;
}

Measure parse_measure_assignment(std::string_view assignment, const Net& net,
                                 const SourceLocation& where) {
  // The first '=' that is not part of '==', '<=', '>=' or '!=' separates name and definition.
  for (std::size_t i = 0; i < assignment.size(); ++i) {
    if (assignment[i] != '=') continue;
    const bool part_of_operator = (i + 1 < assignment.size() && assignment[i + 1] == '=') ||
                                  (i > 0 && (assignment[i - 1] == '<' || assignment[i - 1] == '>' ||
                                             assignment[i - 1] == '!' || assignment[i - 1] == '='));
    if (part_of_operator) continue;
    return parse_measure(assignment.substr(0, i), assignment.substr(i + 1), net, where);
  }
  throw InputError(where,
                   "measure '" + std::string(assignment) + "' must be written NAME=DEFINITION");
}

MeasureRewards measure_rewards(const Measure& measure, const StateSpace& graph, const Ctmc& chain) {
  MeasureRewards out;
  const std::size_t n = chain.size();
  MarkingBuffer m(graph.codec());
  if (measure.kind == MeasureKind::kThroughput) {
    const Transition& t = graph.net().transition(measure.transition);
    if (t.immediate()) {
      out.rewards = immediate_firing_rewards(graph, chain, {measure.transition});
      return out;
    }
    std::vector<double> r(n, 0.0);
    std::vector<TransitionIndex> fired;
    for (std::uint32_t i = 0; i < n; ++i) {
      graph.marking(chain.graph_state(i), m);
      fired.clear();
      graph.policy().enabled(m, fired);
      if (std::binary_search(fired.begin(), fired.end(), measure.transition))
        r[i] = graph.policy().intensity(measure.transition, m.data());
    }
    out.rewards.push_back(std::move(r));
    return out;
  }
  std::vector<double> value(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    graph.marking(chain.graph_state(i), m);
    value[i] = measure.expression->evaluate(m.data());
  }
  if (measure.kind != MeasureKind::kDistribution) {
    out.rewards.push_back(std::move(value));
    return out;
  }
  std::set<long long> ks;
  for (double v : value) ks.insert(std::llround(v));
  for (long long k : ks) {
    std::vector<double> r(n);
    for (std::uint32_t i = 0; i < n; ++i) r[i] = std::llround(value[i]) == k ? 1.0 : 0.0;
    out.values.push_back(k);
    out.rewards.push_back(std::move(r));
  }
  return out;
}

}  // namespace tasknet::analysis
