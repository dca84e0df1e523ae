// The monitor's view of trace lines (unit): a robot's predicate line read without a JSON
// document gives what the document gives, and anything else is left to the full reader.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "monitor/src/predicate_line.hpp"
#include "monitor/src/team_view.hpp"

namespace tasknet {
namespace {

using nlohmann::json;
using runtime::monitor::read_predicate_line;
using runtime::monitor::TeamView;

json predicates_line() {
  return {{"t", 2.5},
          {"ev", "predicates"},
          {"process", "R2"},
          {"episode", 3},
          {"tick", 41},
          {"changes",
           {{{"name", "R2HasBall"}, {"value", true}, {"source", "world"}},
            {{"name", "R2GotR1_Ready"}, {"value", false}, {"source", "comm"}}}}};
}

TEST(MonitorView, APredicateLineReadWithoutADocumentIsTheSameAsWithOne) {
  const json line = predicates_line();
  const auto read = read_predicate_line(line.dump());
  ASSERT_TRUE(read.has_value());
  EXPECT_EQ(read->episode, 3u);
  EXPECT_EQ(read->tick, 41u);
  EXPECT_DOUBLE_EQ(read->t, 2.5);
  ASSERT_EQ(read->changes.size(), 2u);
  EXPECT_EQ(read->changes[0].name, "R2HasBall");
  EXPECT_TRUE(read->changes[0].value);
  EXPECT_EQ(read->changes[0].source, "world");
  EXPECT_EQ(read->changes[1].name, "R2GotR1_Ready");
  EXPECT_FALSE(read->changes[1].value);

  // Both ways into the view give the same state.
  TeamView by_document({"R1", "R2"}, {}), by_events({"R1", "R2"}, {});
  by_document.apply("R2", 17, line);
  by_events.apply_predicates("R2", 17, *read);
  EXPECT_EQ(by_document.to_json().dump(), by_events.to_json().dump());
  EXPECT_EQ(by_events.to_json()["world"]["predicates"], json({{"R2HasBall", true}}));
}

TEST(MonitorView, AnythingButAPredicateLineIsLeftToTheFullReader) {
  json marking = {{"t", 1.0},  {"ev", "marking"},     {"process", "R1"}, {"episode", 1},
                  {"tick", 3}, {"marked", {"a.R1X"}}, {"firings", 1}};
  EXPECT_FALSE(read_predicate_line(marking.dump()).has_value());
  EXPECT_FALSE(read_predicate_line("{\"ev\":\"predicates\",\"changes\":[").has_value());
  json no_value = predicates_line();
  no_value["changes"][0].erase("value");
  EXPECT_FALSE(read_predicate_line(no_value.dump()).has_value());
  json nested = predicates_line();
  nested["changes"][0]["name"] = json::array({"x"});
  EXPECT_FALSE(read_predicate_line(nested.dump()).has_value());
  EXPECT_FALSE(read_predicate_line("not json").has_value());
}

}  // namespace
}  // namespace tasknet
