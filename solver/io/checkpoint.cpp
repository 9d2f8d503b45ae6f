#include "io/checkpoint.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include <fcntl.h>
#include <unistd.h>

#include "core/error.hpp"
#include "core/state_hash.hpp"
#include "io/atomic_file.hpp"

namespace sphfdem {

namespace {

constexpr char magic[8] = {'S', 'P', 'H', 'F', 'C', 'K', 'P', 'T'};
constexpr char end_magic[8] = {'C', 'K', 'P', 'T', 'E', 'N', 'D', '!'};
constexpr std::uint32_t byte_order = 0x01020304u;

template <class T> void put_number(std::string& out, T v) {
  const char* p = reinterpret_cast<const char*>(&v);
  out.append(p, sizeof v);
}
void put_string(std::string& out, const std::string& s) {
  put_number<std::uint64_t>(out, s.size());
  out += s;
}

std::uint64_t checksum(const char* data, std::size_t n) {
  StateHash h;
  h.add(std::string(data, n));
  return h.value();
}

// Reads the file's bytes in order; every read past the end is an input error naming the file.
class Cursor {
 public:
  Cursor(const std::string& bytes, std::size_t end, const std::filesystem::path& file)
      : bytes_(bytes), end_(end), file_(file) {}
  template <class T> T number() {
    T v{};
    take(&v, sizeof v);
    return v;
  }
  std::string string() {
    const auto n = number<std::uint64_t>();
    SPHFDEM_REQUIRE(input, n <= end_ - pos_, file_.string() << ": damaged checkpoint (a length runs past the end)");
    std::string s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::size_t position() const { return pos_; }

 private:
  void take(void* out, std::size_t n) {
    SPHFDEM_REQUIRE(input, n <= end_ - pos_, file_.string() << ": damaged checkpoint (it ends inside a record)");
    std::memcpy(out, bytes_.data() + pos_, n);
    pos_ += n;
  }
  const std::string& bytes_;
  std::size_t end_, pos_ = 0;
  const std::filesystem::path& file_;
};

bool is_checkpoint_name(const std::filesystem::path& p) {
  const std::string n = p.filename().string();
  return n.size() == 11 + 12 + 5 && n.rfind("checkpoint_", 0) == 0 && n.substr(n.size() - 5) == ".ckpt";
}

}  // namespace

std::filesystem::path checkpoint_path(const std::filesystem::path& folder, std::int64_t step) {
  char name[48];
  std::snprintf(name, sizeof name, "checkpoint_%012lld.ckpt", static_cast<long long>(step));
  return folder / name;
}

std::filesystem::path write_checkpoint(const std::filesystem::path& folder, const CheckpointHeader& header,
                                       const StateArchive& state, int keep) {
  std::string out;
  std::size_t size = 256;
  for (const auto& [key, r] : state.records()) size += key.size() + r.data.size() + 32;
  out.reserve(size);
  out.append(magic, sizeof magic);
  put_number<std::uint32_t>(out, header.format);
  put_number<std::uint32_t>(out, byte_order);
  put_string(out, header.program_version);
  put_string(out, header.git_revision);
  put_string(out, header.scene_hash);
  put_number<std::int64_t>(out, header.step);
  put_number<double>(out, header.time);
  put_number<std::uint64_t>(out, state.records().size());
  for (const auto& [key, r] : state.records()) {
    put_string(out, key);
    put_number<std::uint8_t>(out, static_cast<std::uint8_t>(r.type));
    put_number<std::uint32_t>(out, r.element_size);
    put_string(out, r.data);
  }
  put_number<std::uint64_t>(out, checksum(out.data(), out.size()));
  out.append(end_magic, sizeof end_magic);

  std::filesystem::create_directories(folder);
  const std::filesystem::path file = checkpoint_path(folder, header.step);
  const std::filesystem::path tmp = partial_path(file);
  {
    // POSIX I/O for fsync: the rename must not reach the disk before the data does, or a crash
    // of the machine (not only of the run) could leave a complete-looking name on a short file.
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    SPHFDEM_REQUIRE(internal, fd >= 0, "cannot write " << tmp);
    std::size_t done = 0;
    while (done < out.size()) {
      const ssize_t n = ::write(fd, out.data() + done, out.size() - done);
      if (n <= 0) {
        ::close(fd);
        SPHFDEM_FAIL(internal, "write failed for " << tmp << " (disk full?)");
      }
      done += static_cast<std::size_t>(n);
    }
    const bool synced = ::fsync(fd) == 0;
    ::close(fd);
    SPHFDEM_REQUIRE(internal, synced, "cannot flush " << tmp << " to disk");
  }
  commit_partial(file);
  // The newest `keep` stay; older ones, and partial files of older steps, go.
  std::vector<std::filesystem::path> complete = list_checkpoints(folder);
  if (keep > 0 && complete.size() > static_cast<std::size_t>(keep)) {
    for (std::size_t i = 0; i + static_cast<std::size_t>(keep) < complete.size(); ++i) {
      std::error_code ec;
      std::filesystem::remove(complete[i], ec);
    }
  }
  return file;
}

namespace {

constexpr std::size_t trailer_size = sizeof(std::uint64_t) + sizeof end_magic;

std::string file_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  SPHFDEM_REQUIRE(input, in.good(), file.string() << ": cannot open the checkpoint");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Empty when the bytes are a whole checkpoint (header, end marker, checksum), else why not.
std::string incomplete(const std::string& bytes) {
  if (bytes.size() < sizeof magic + trailer_size || bytes.compare(0, sizeof magic, magic, sizeof magic) != 0)
    return "not a sphfdem checkpoint (no SPHFCKPT header)";
  if (bytes.compare(bytes.size() - sizeof end_magic, sizeof end_magic, end_magic, sizeof end_magic) != 0)
    return "incomplete checkpoint (truncated: no end marker)";
  const std::size_t body = bytes.size() - trailer_size;
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + body, sizeof stored);
  if (stored != checksum(bytes.data(), body)) return "damaged checkpoint (checksum differs)";
  return {};
}

CheckpointFile parse_checkpoint(const std::string& bytes, const std::filesystem::path& file) {
  const std::string problem = incomplete(bytes);
  SPHFDEM_REQUIRE(input, problem.empty(), file.string() << ": " << problem);
  const std::size_t body = bytes.size() - trailer_size;
  Cursor c(bytes, body, file);
  for (std::size_t i = 0; i < sizeof magic; ++i) c.number<char>();
  CheckpointFile out;
  out.path = file;
  out.header.format = c.number<std::uint32_t>();
  SPHFDEM_REQUIRE(input, out.header.format == checkpoint_format,
                  file.string() << ": checkpoint format " << out.header.format << "; this program reads format "
                                << checkpoint_format);
  SPHFDEM_REQUIRE(input, c.number<std::uint32_t>() == byte_order,
                  file.string() << ": checkpoint written on a machine of the other byte order");
  out.header.program_version = c.string();
  out.header.git_revision = c.string();
  out.header.scene_hash = c.string();
  out.header.step = c.number<std::int64_t>();
  out.header.time = c.number<double>();
  const auto records = c.number<std::uint64_t>();
  out.state.source = file.string();
  for (std::uint64_t k = 0; k < records; ++k) {
    const std::string key = c.string();
    StateArchive::Record r;
    r.type = static_cast<StateArchive::Type>(c.number<std::uint8_t>());
    r.element_size = c.number<std::uint32_t>();
    r.data = c.string();
    out.state.insert(key, std::move(r));
  }
  SPHFDEM_REQUIRE(input, c.position() == body, file.string() << ": damaged checkpoint (bytes after the last record)");
  return out;
}

}  // namespace

CheckpointFile read_checkpoint(const std::filesystem::path& file) { return parse_checkpoint(file_bytes(file), file); }

std::vector<std::filesystem::path> list_checkpoints(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) return files;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
    if (entry.is_regular_file() && is_checkpoint_name(entry.path())) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::optional<CheckpointFile> read_newest_checkpoint(const std::filesystem::path& folder,
                                                     std::vector<std::string>* skipped) {
  std::error_code ec;
  if (skipped && std::filesystem::is_directory(folder, ec))
    for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
      if (entry.path().extension() == ".part") skipped->push_back(entry.path().string() + ": partial (never completed)");
  std::vector<std::filesystem::path> files = list_checkpoints(folder);
  for (auto it = files.rbegin(); it != files.rend(); ++it) {
    // A truncated or damaged file is passed over: the one before it may still be good. A whole
    // file of another format is not: parse_checkpoint refuses it, naming the format.
    const std::string bytes = file_bytes(*it);
    const std::string problem = incomplete(bytes);
    if (!problem.empty()) {
      if (skipped) skipped->push_back(it->string() + ": " + problem);
      continue;
    }
    return parse_checkpoint(bytes, *it);
  }
  return std::nullopt;
}

}  // namespace sphfdem
