// Atomic file creation: write to "<dir>/.<name>.tmp-<pid>-<n>", then rename onto the path.
#include "partrans/io/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <fmt/format.h>
#include <unistd.h>

#include "partrans/core/error.hpp"

namespace partrans::io {

namespace fs = std::filesystem;

namespace {

/// A name in the destination's folder (so the rename stays on one file system), hidden, and
/// unique per process and call (threads writing the same path do not share a temporary).
fs::path temporary_for(const fs::path& destination) {
  static std::atomic<unsigned long> counter{0};
  const fs::path folder = destination.parent_path();
  const std::string name = fmt::format(".{}.tmp-{}-{}", destination.filename().string(),
                                       static_cast<long>(::getpid()), counter++);
  return folder.empty() ? fs::path(name) : folder / name;
}

std::string errno_message(int code) { return std::error_code(code, std::generic_category()).message(); }

}  // namespace

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  const fs::path destination(path);
  PARTRANS_REQUIRE(!path.empty() && destination.has_filename(), IoError,
                   fmt::format("{}: expected a file path (with a file name), not a folder", path));
  std::error_code ec;
  const fs::path folder = destination.parent_path().empty() ? fs::path(".") : destination.parent_path();
  PARTRANS_REQUIRE(fs::is_directory(folder, ec), IoError,
                   fmt::format("{}: cannot write file: folder '{}' does not exist", path, folder.string()));
  PARTRANS_REQUIRE(!fs::is_directory(destination, ec), IoError,
                   fmt::format("{}: cannot write file: a folder of that name exists", path));

  const fs::path temporary = temporary_for(destination);
  try {
    write(temporary.string());
  } catch (...) {
    fs::remove(temporary, ec);
    throw;
  }
  if (!fs::is_regular_file(temporary, ec)) {
    fs::remove(temporary, ec);
    throw IoError(fmt::format("{}: the writer did not create the temporary file '{}'", path,
                              temporary.string()));
  }
  fs::rename(temporary, destination, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw IoError(fmt::format("{}: cannot rename the temporary file '{}' onto it ({})", path,
                              temporary.string(), ec.message()));
  }
}

void write_text_atomically(const std::string& path, const std::string& text) {
  write_atomically(path, [&](const std::string& temporary) {
    errno = 0;
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out)
      throw IoError(fmt::format("{}: cannot open the temporary file '{}' for writing ({})", path,
                                temporary, errno_message(errno)));
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out)
      throw IoError(fmt::format("{}: writing {} bytes to the temporary file '{}' failed ({})", path,
                                text.size(), temporary, errno_message(errno)));
  });
}

}  // namespace partrans::io
