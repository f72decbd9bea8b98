// The message of the divelab::Error a call throws ("" when it throws none),
// for tests that check what an error says.
#pragma once

#include <functional>
#include <string>

#include "core/error.h"

namespace divelab::testing_support {

inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace divelab::testing_support
