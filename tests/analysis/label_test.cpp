#include "tasknet/analysis/label.hpp"

#include <gtest/gtest.h>

namespace tasknet::analysis {
namespace {

TEST(PlaceLabel, ParsesThesisPrefixes) {
  EXPECT_EQ(parse_place_label("predicate.SeeBall").kind, PlaceKind::kPredicate);
  EXPECT_EQ(parse_place_label("p.SeeBall").kind, PlaceKind::kPredicate);
  EXPECT_EQ(parse_place_label("action.CatchBall").kind, PlaceKind::kAction);
  EXPECT_EQ(parse_place_label("a.CatchBall").kind, PlaceKind::kAction);
  EXPECT_EQ(parse_place_label("task.Get_Ball").kind, PlaceKind::kTask);
  EXPECT_EQ(parse_place_label("t.Get_Ball").kind, PlaceKind::kTask);
  EXPECT_EQ(parse_place_label("message.Send_Ready").kind, PlaceKind::kMessage);
  EXPECT_EQ(parse_place_label("m.Send_Ready").kind, PlaceKind::kMessage);
  EXPECT_EQ(parse_place_label("counter.R2Recv").kind, PlaceKind::kCounter);
  EXPECT_EQ(parse_place_label("c.R2Recv").kind, PlaceKind::kCounter);
  EXPECT_EQ(parse_place_label("P1").kind, PlaceKind::kMemory);
  EXPECT_EQ(parse_place_label("pending").kind, PlaceKind::kMemory);
}

TEST(PlaceLabel, ParsesFlagsNegationAndOutput) {
  const PlaceLabel r = parse_place_label("p.r.NOT_SeeBall");
  EXPECT_TRUE(r.running_condition);
  EXPECT_TRUE(r.negated);
  EXPECT_EQ(r.name, "SeeBall");
  EXPECT_EQ(r.merge_key(), "predicate.NOT_SeeBall");
  const PlaceLabel e = parse_place_label("predicate.e.HasBall");
  EXPECT_TRUE(e.desired_effect);
  EXPECT_EQ(e.merge_key(), parse_place_label("p.HasBall").merge_key());
  EXPECT_TRUE(parse_place_label("a.o.Kick2Goal").output);
  EXPECT_TRUE(parse_place_label("action.Kick2Goal.o").output);
  EXPECT_EQ(parse_place_label("action.Kick2Goal.o").name, "Kick2Goal");
}

TEST(PlaceLabel, KeepsTemplateTags) {
  const PlaceLabel l = parse_place_label("p.(&!Rx)CloseToBall");
  EXPECT_EQ(l.kind, PlaceKind::kPredicate);
  EXPECT_EQ(l.name, "(&!Rx)CloseToBall");
}

TEST(PlaceLabel, ComplementTogglesNegation) {
  EXPECT_EQ(complement(parse_place_label("p.SeeBall")).canonical(), "predicate.NOT_SeeBall");
  EXPECT_EQ(complement(parse_place_label("p.NOT_SeeBall")).canonical(), "predicate.SeeBall");
  EXPECT_EQ(complement(parse_place_label("a.CatchBall")).canonical(), "action.NOT_CatchBall");
}

}  // namespace
}  // namespace tasknet::analysis
