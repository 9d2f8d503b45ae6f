#include "core/error.hpp"

namespace sphfdem {

int Error::exit_code() const {
  switch (kind_) {
    case ErrorKind::input: return 2;
    case ErrorKind::instability: return 3;
    case ErrorKind::internal: return 4;
  }
  return 4;
}

namespace detail {
[[noreturn]] void fail(ErrorKind kind, const std::string& message, const char* file, int line) {
  // Input and instability messages are for the user; the source location only helps with bugs.
  if (kind == ErrorKind::internal) {
    throw Error(kind, message + " [internal error at " + file + ":" + std::to_string(line) + "]");
  }
  throw Error(kind, message);
}
}  // namespace detail

}  // namespace sphfdem
