#pragma once
// Checkpoint files: a StateArchive (core/state_archive.hpp) with a header, written atomically
// into a run's checkpoint folder, the newest two kept.
//
// The format is our own small binary one, not HDF5. A checkpoint is a bag of named records of
// raw bytes (arrays of doubles, counters, plain structs, text), read back only by the same
// program version, so HDF5's self-description and portability buy nothing here; what matters
// is that a file is either complete or recognisably not. A trailer with a checksum over every
// byte before it tells a truncated or damaged file (a killed writer, a full disk) from a good
// one without any library's error paths, and doubles are copied as bytes (bit for bit).
//
//   "SPHFCKPT" | u32 format | u32 0x01020304 (byte order)
//   str program version | str git revision | str scene hash | i64 step | f64 time
//   u64 records, then per record: str key | u8 type | u32 element size | u64 bytes | bytes
//   u64 FNV-1a 64 of everything above | "CKPTEND!"
// (str: u64 length, then the bytes; numbers little-endian as this machine writes them; the
// byte-order word refuses a file from a machine of the other order.)
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/state_archive.hpp"

namespace sphfdem {

inline constexpr std::uint32_t checkpoint_format = 1;

struct CheckpointHeader {
  std::uint32_t format = checkpoint_format;
  std::string program_version;  // build_info::version()
  std::string git_revision;     // build_info::git_revision()
  std::string scene_hash;       // model/checkpointing.hpp: scene_hash()
  std::int64_t step = 0;
  double time = 0.0;            // [s], the value the run loop reports (the compensated sum's value)
};

struct CheckpointFile {
  std::filesystem::path path;
  CheckpointHeader header;
  StateArchive state;
};

// "checkpoint_<step, 12 digits>.ckpt": names sort as steps do.
std::filesystem::path checkpoint_path(const std::filesystem::path& folder, std::int64_t step);

// Writes the checkpoint under "<name>.part", flushed to disk, then renames it, and then deletes
// all but the newest `keep` complete checkpoints of the folder (the previous one stays until
// the new one is complete). Returns the file written. Throws Error(internal) on I/O failure.
std::filesystem::path write_checkpoint(const std::filesystem::path& folder, const CheckpointHeader& header,
                                       const StateArchive& state, int keep = 2);

// Reads one checkpoint. Throws Error(input) naming the file for a file that is truncated,
// damaged, of another format or byte order.
CheckpointFile read_checkpoint(const std::filesystem::path& file);

// The newest complete checkpoint of a folder, or nothing. ".part" files and files that fail
// read_checkpoint are passed over (a run killed while writing one leaves the previous one
// newest); what was passed over, and why, goes to `skipped` when given.
std::optional<CheckpointFile> read_newest_checkpoint(const std::filesystem::path& folder,
                                                     std::vector<std::string>* skipped = nullptr);

// The complete checkpoints' files in a folder, oldest first (by name: step order).
std::vector<std::filesystem::path> list_checkpoints(const std::filesystem::path& folder);

}  // namespace sphfdem
