#pragma once
// The one way tests assert a diagnostic: the statement throws tasknet::InputError whose whole
// text is `message` ("file:line: error: ...").
//
//   testing::expect_input_error([&] { parse_query("Q=? [F b]", net); },
//                               "in query 'Q=? [F b]': expected ...");

#include <gtest/gtest.h>

#include <string>

#include "tasknet/core/diagnostic.hpp"

namespace tasknet::testing {

template <typename Statement>
void expect_input_error(Statement&& statement, const std::string& message,
                        const std::string& context = {}) {
  try {
    statement();
    ADD_FAILURE() << "accepted, expected the error: " << message << "\n" << context;
  } catch (const tasknet::InputError& e) {
    EXPECT_EQ(std::string(e.what()), message) << context;
  }
}

}  // namespace tasknet::testing
