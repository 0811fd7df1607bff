// Checks of what a call throws: the message of the expected exception, and the parts it must
// contain.
#pragma once

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

namespace pkmlab::testing {

// The message of the E that f throws; "" with a failure saying `unthrown` when f returns.
template <class E, class F>
std::string what_thrown(F&& f, const std::string& unthrown = "no exception") {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << unthrown;
  return "";
}

// Every one of `parts` in the message `what`.
inline void expect_parts(const std::string& what, std::initializer_list<std::string> parts) {
  for (const std::string& p : parts)
    EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
}

}  // namespace pkmlab::testing
