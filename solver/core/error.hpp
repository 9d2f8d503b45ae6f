#pragma once
// One error facility for the whole solver (DESIGN.md §5 exit codes). Library code never calls
// exit() or abort(): it throws one of these, and only the CLI turns them into exit codes.
#include <sstream>
#include <stdexcept>
#include <string>

namespace sphfdem {

enum class ErrorKind {
  input,        // bad scene or command line: exit code 2, detected before any work starts
  instability,  // the run went unstable: exit code 3, last good state written
  internal,     // a broken invariant (a bug) or an I/O failure: exit code 4
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }
  int exit_code() const;

 private:
  ErrorKind kind_;
};

namespace detail {
[[noreturn]] void fail(ErrorKind kind, const std::string& message, const char* file, int line);
}

}  // namespace sphfdem

// SPHFDEM_VERIFY(cond, stream-expression): an invariant of the code; failing it is a bug.
#define SPHFDEM_VERIFY(cond, msg)                                                         \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::ostringstream sphfdem_os_;                                                     \
      sphfdem_os_ << msg;                                                                 \
      ::sphfdem::detail::fail(::sphfdem::ErrorKind::internal, sphfdem_os_.str(), __FILE__, \
                              __LINE__);                                                  \
    }                                                                                     \
  } while (0)

// SPHFDEM_REQUIRE(kind, cond, stream-expression): a condition on the user's input or on the
// state of a run; the message must say what, where and what is allowed.
#define SPHFDEM_REQUIRE(kind, cond, msg)                                                      \
  do {                                                                                        \
    if (!(cond)) {                                                                            \
      std::ostringstream sphfdem_os_;                                                         \
      sphfdem_os_ << msg;                                                                     \
      ::sphfdem::detail::fail(::sphfdem::ErrorKind::kind, sphfdem_os_.str(), __FILE__, __LINE__); \
    }                                                                                         \
  } while (0)

#define SPHFDEM_FAIL(kind, msg)                                                                \
  do {                                                                                         \
    std::ostringstream sphfdem_os_;                                                            \
    sphfdem_os_ << msg;                                                                        \
    ::sphfdem::detail::fail(::sphfdem::ErrorKind::kind, sphfdem_os_.str(), __FILE__, __LINE__); \
  } while (0)
