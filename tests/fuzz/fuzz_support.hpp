#pragma once
// Shared by the fuzz harnesses of the readers (tests/fuzz/fuzz_*.cpp). Each harness defines
// LLVMFuzzerTestOneInput; it is linked either with libFuzzer (the `fuzz` preset, clang with
// ASan and UBSan) or with replay_main.cpp (every build: the committed corpus as a ctest).
//
// The contract a harness checks: on any input a reader returns a result that satisfies its
// documented invariants, or throws Error(input) (bad input, exit 2). Everything else is a
// finding and aborts, so that libFuzzer saves the input and the replay test fails: an Error of
// another kind (internal means a broken invariant, i.e. a bug reached from bad input), any other
// exception (std::out_of_range from a stray std::stoul, std::bad_alloc from a size taken on
// trust), a crash or a sanitizer report.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <typeinfo>

#include <unistd.h>

#include "core/error.hpp"

namespace sphfdem::fuzz {

[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "FUZZ FINDING: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();  // a test harness, not solver/: abort is how libFuzzer and ctest see a failure
}

inline void check(bool ok, const std::string& what) {
  if (!ok) finding("invariant broken: " + what);
}

// Runs one call of a reader; only Error(input) may leave it.
template <class F>
void expect_input_errors_only(F&& call) {
  try {
    call();
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::input) finding(std::string("an Error that is not ErrorKind::input: ") + e.what());
  } catch (const std::exception& e) {
    finding(std::string("an exception escaped the reader: ") + typeid(e).name() + ": " + e.what());
  } catch (...) {
    finding("a non-standard exception escaped the reader");
  }
}

// The readers of files take a path: the input is written to a file with the extension the
// reader (or GDAL) goes by, in a folder of this process's own (replays may run side by side).
// The folder is removed when the process ends normally.
class InputFile {
 public:
  explicit InputFile(const std::string& extension) {
    dir_ = std::filesystem::temp_directory_path() / ("sphfdem_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    path_ = dir_ / ("input" + extension);
  }
  ~InputFile() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  const std::filesystem::path& write(const std::uint8_t* data, std::size_t size) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) finding("cannot write the fuzz input to " + path_.string());
    return path_;
  }

 private:
  std::filesystem::path dir_, path_;
};

}  // namespace sphfdem::fuzz
