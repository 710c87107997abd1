// Internal-invariant checks for autocal.
//
// Two kinds of error exist in autocal (docs/ARCHITECTURE.md): bad input from
// a user, which is returned as a status with a message naming the file and the
// fix, and a broken invariant inside the code, which is a bug. AUTOCAL_CHECK is
// for the second kind only: it throws autocal::InternalError, never exits.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace autocal {

class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace detail {
[[noreturn]] inline void FailCheck(const char* condition, const char* file, int line,
                                   const std::string& what) {
  std::ostringstream out;
  out << "internal error (a bug in autocal, please report it): " << file << ":" << line
      << ": check `" << condition << "` failed";
  if (!what.empty()) out << ": " << what;
  throw InternalError(out.str());
}
}  // namespace detail

}  // namespace autocal

#define AUTOCAL_CHECK(condition, what)                                            \
  do {                                                                            \
    if (!(condition)) {                                                           \
      std::ostringstream autocal_check_stream_;                                   \
      autocal_check_stream_ << what;                                              \
      ::autocal::detail::FailCheck(#condition, __FILE__, __LINE__,                \
                                   autocal_check_stream_.str());                  \
    }                                                                             \
  } while (false)
