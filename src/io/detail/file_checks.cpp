#include "detail/file_checks.hpp"

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <system_error>

#include <unistd.h>

#include <fmt/format.h>

#include "partrans/core/error.hpp"

namespace partrans::io::detail {

void require_readable(const std::string& path) {
  std::error_code ec;
  PARTRANS_REQUIRE(!std::filesystem::is_directory(path, ec), IoError, path + ": cannot open file (it is a folder)");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int code = errno;
    throw IoError(code ? fmt::format("{}: cannot open file ({})", path,
                                     std::error_code(code, std::generic_category()).message())
                       : path + ": cannot open file");
  }
}

bool ends_with_closing_tag(const std::string& path) {
  static constexpr std::string_view tag = "</VTKFile>";
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  const std::streamoff size = in.tellg();
  const std::streamoff tail = std::min<std::streamoff>(size, 256);
  if (!in || tail <= 0) return false;
  std::string end(static_cast<std::size_t>(tail), '\0');
  in.seekg(size - tail);
  in.read(end.data(), tail);
  if (!in) return false;
  const auto last = end.find_last_not_of(" \t\r\n");
  return last != std::string::npos && last + 1 >= tag.size() &&
         std::string_view(end).substr(last + 1 - tag.size(), tag.size()) == tag;
}

void require_memory_for(const std::string& path, double values, const std::string& what) {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return;  // unknown: let the allocation decide
  const double memory = double(pages) * double(page);
  const double needed = 2 * values * double(sizeof(double));
  constexpr double gib = 1024.0 * 1024.0 * 1024.0;
  PARTRANS_REQUIRE(needed <= memory, IoError,
                   fmt::format("{}: {} needs about {:.3g} GiB, more than the {:.3g} GiB of memory of this machine; is "
                               "the header right?",
                               path, what, needed / gib, memory / gib));
}

}  // namespace partrans::io::detail
