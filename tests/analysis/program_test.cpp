// The one exit-status ladder of every program: what a body throws becomes the documented status.
#include "tasknet/core/program.hpp"

#include <gtest/gtest.h>

#include <new>
#include <stdexcept>

#include "tasknet/core/diagnostic.hpp"

namespace tasknet {
namespace {

struct Outcome {
  int status;
  std::string err;
};

Outcome run(const std::function<int()>& body, const FailureReport& report = {}) {
  ::testing::internal::CaptureStderr();
  const int status = run_program("prog", body, exit_status::kIncomplete, report);
  return {status, ::testing::internal::GetCapturedStderr()};
}

TEST(Program, WhatTheBodyThrowsBecomesItsExitStatus) {
  const Outcome done = run([] { return 7; });
  EXPECT_EQ(done.status, 7);
  EXPECT_EQ(done.err, "");
  const Outcome bad = run([]() -> int { throw tasknet::InputError({"f.yaml", 3}, "no"); });
  EXPECT_EQ(bad.status, exit_status::kBadInput);
  EXPECT_EQ(bad.err, "f.yaml:3: error: no\n");
  const Outcome full = run([]() -> int { throw tasknet::WriteError("out.json: disk full"); });
  EXPECT_EQ(full.status, exit_status::kRunFailed);
  EXPECT_EQ(full.err, "prog: error: out.json: disk full\n");
  const Outcome memory = run([]() -> int { throw std::bad_alloc(); });
  EXPECT_EQ(memory.status, exit_status::kIncomplete);
  EXPECT_EQ(memory.err, "prog: error: out of memory\n");
  // Not only runtime errors: a logic error ended the world with SIGABRT.
  const Outcome other = run([]() -> int { throw std::logic_error("broken"); });
  EXPECT_EQ(other.status, exit_status::kIncomplete);
  EXPECT_EQ(other.err, "prog: error: broken\n");
}

TEST(Program, ARobotOrWorldReportsItsOwnFailures) {
  std::string reported;
  const FailureReport report = [&](const std::exception& e) { reported = e.what(); };
  const Outcome lost = run([]() -> int { throw std::runtime_error("peer lost"); }, report);
  EXPECT_EQ(lost.status, exit_status::kIncomplete);
  EXPECT_EQ(lost.err, "");
  EXPECT_EQ(reported, "peer lost");
  const Outcome full = run([]() -> int { throw tasknet::WriteError("trace: disk full"); }, report);
  EXPECT_EQ(full.status, exit_status::kRunFailed);
  EXPECT_EQ(reported, "trace: disk full");
}

}  // namespace
}  // namespace tasknet
