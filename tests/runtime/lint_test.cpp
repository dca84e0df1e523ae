// tasknet lint: each check on a scenario that has the mistake, and none on the thesis scenarios.
#include "tasknet/launch/lint.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace tasknet::runtime {
namespace {

const std::string kSource = TASKNET_SOURCE_DIR;

std::string lint_text(const std::string& file, const std::vector<std::string>& sets = {},
                      const LintOptions& options = {}) {
  const analysis::Scenario s = analysis::load_scenario(file, sets);
  const analysis::ScenarioNet net = analysis::build_scenario(s);
  std::string out;
  for (const Finding& f : lint(s, net, options)) out += format_finding(f);
  return out;
}

TEST(Lint, TheThesisScenariosHaveNoFinding) {
  for (const auto& e : std::filesystem::directory_iterator(kSource + "/configs/thesis")) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_EQ(lint_text(e.path().string()), "") << e.path();
  }
}

TEST(Lint, FindsEveryMistakeOfAThreeRobotPass) {
  const std::string dir = kSource + "/tests/data/lint/";
  EXPECT_EQ(
      lint_text(dir + "mistakes.yaml"),
      dir +
          "models/tasks.yaml:32: warning: R3 waits for 'Go' from R1, which R1 never sends "
          "[never-sent]\n"
          "  hint: give R1's plan m.R1SendR3_Go, or remove the receive (it can never end)\n" +
          dir +
          "models/tasks.yaml:6: warning: R1 waits for 'Ready2ReceiveBall' from R2, which R2 "
          "never sends [never-sent]\n"
          "  hint: give R2's plan m.R2SendR1_Ready2ReceiveBall, or remove the receive (it can "
          "never end)\n" +
          dir +
          "models/tasks.yaml:18: warning: R2 sends 'ReadyNow' to R1, which R1 never receives "
          "[never-received]\n"
          "  hint: the message can never arrive anywhere; give R1's plan m.R1RecvR2_ReadyNow\n" +
          dir +
          "mistakes.yaml:8: warning: no initial predicate names R3 (they name R1, R2) "
          "[no-initial-state]\n"
          "  hint: list R3's true predicates under 'initial', as for R1; without them R3 starts "
          "in a state no robot of the team is in\n" +
          dir +
          "mistakes.yaml:4: warning: R3 never starts an action in any reachable marking "
          "[never-acts]\n"
          "  hint: check R3's initial predicates and the conditions of its plan's first "
          "transitions\n" +
          dir +
          "mistakes.yaml:12: warning: measure 'both_stand_by' names R1, R2 but not R3 "
          "[measure-robots]\n"
          "  hint: the team has 3 robots: write the measure for each of them, or name one robot "
          "only\n");
}

// The coordinated soccer is written for any number of robots (RxSeeBall, sum(Rx: ...)): a fourth
// robot gets its initial predicates and is counted by every measure. (Written out for R1-R3, as
// it was, the fourth robot never played and the numbers equalled the three-robot run.)
TEST(Lint, AFourthSoccerRobotIsCoveredByTheTemplateForms) {
  const std::string file = kSource + "/configs/thesis/coordinated_soccer.yaml";
  LintOptions static_only;
  static_only.explore = false;
  EXPECT_EQ(lint_text(file, {"robots=4"}, static_only), "");
  EXPECT_EQ(lint_text(file, {"robots=5"}, static_only), "");
}

TEST(Lint, NamesTheFieldPredicatesTheOdeFieldDoesNotCompute) {
  const std::string file = kSource + "/configs/thesis/identification.yaml";
  LintOptions ode;
  ode.world = team_options::World::kOde;
  EXPECT_EQ(lint_text(file, {}, ode),
            file +
                ":1: warning: the ODE field computes no predicate named BallMovingFast, "
                "BallKicked [field-predicates]\n"
                "  hint: nothing reads them; they keep their initial values on the field\n");
  EXPECT_EQ(lint_text(file), "");  // the GSPN world computes every predicate of the models
}

TEST(Lint, ABoundTooSmallIsSaidNotPassedOver) {
  LintOptions small;
  small.max_markings = 10;
  const std::string file = kSource + "/configs/thesis/pass.yaml";
  EXPECT_EQ(lint_text(file, {}, small),
            file +
                ":14: warning: not checked whether every robot acts: the net has more than 10 "
                "markings [never-acts]\n"
                "  hint: raise the bound with --max-states\n");
  LintOptions tight;
  tight.max_bytes = 1;  // passed by the initial marking alone
  tight.threads = 1;
  EXPECT_EQ(lint_text(file, {}, tight),
            file +
                ":14: warning: not checked whether every robot acts: the net's markings passed the "
                "memory limit (1 explored) [never-acts]\n"
                "  hint: raise the bound with --max-memory\n");
}

}  // namespace
}  // namespace tasknet::runtime
