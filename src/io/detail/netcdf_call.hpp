#pragma once
// Private to partrans_io: the one place where the NetCDF C library is called. Every nc_*
// call of the NetCDF reader and writer goes through one method of NetcdfFile, which turns a
// nonzero status into an IoError
//   "PATH: <what was being done> (variable 'u'): <nc_strerror>"
// (without the variable part for the file itself and global attributes). The NetCDF C
// library is not thread-safe: a NetcdfFile holds a process-wide lock from open or create to
// close, so files are handled one at a time, whatever thread asks.
#include <cstddef>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <netcdf.h>

namespace partrans::io::detail {

/// Throws IoError "PATH: WHAT (variable 'VARIABLE'): nc_strerror(status)" unless status is
/// NC_NOERR; no variable part when `variable` is empty. A hint follows the library's words
/// for the statuses that have a likely cause (unknown format, HDF5 error).
void netcdf_check(int status, const std::string& path, std::string_view what, std::string_view variable = {});

/// A variable of an open file: id, name, type and dimension ids (slowest first).
struct NcVariable {
  int id = NC_GLOBAL;
  std::string name;  ///< empty for NC_GLOBAL (global attributes)
  nc_type type = NC_NAT;
  std::vector<int> dimensions;
  bool numeric() const { return type != NC_CHAR && type >= NC_BYTE && type <= NC_UINT64; }
};

/// A dimension of an open file.
struct NcDimension {
  int id = -1;
  std::string name;
  std::size_t length = 0;
};

/// An attribute's type and number of values (characters for text).
struct NcAttribute {
  nc_type type = NC_NAT;
  std::size_t length = 0;
  bool text() const { return type == NC_CHAR || type == NC_STRING; }
};

/// One open NetCDF file (root group only). Move-only; the destructor closes a file opened
/// for reading and aborts (discards) one being written that close() was not called on.
class NetcdfFile {
public:
  /// Opens `path` read-only. For the classic formats (CDF-1, -2, -5), also checks from the
  /// header's variable offsets that the file holds all its data: the library reads a
  /// truncated classic file without error, as zeros.
  static NetcdfFile open(const std::string& path);
  /// Creates (clobbers) `path` as a NetCDF-4 file; messages name `shown` (the destination
  /// of an atomic write rather than its temporary name).
  static NetcdfFile create(const std::string& path, const std::string& shown);

  NetcdfFile(NetcdfFile&& other) noexcept;
  NetcdfFile& operator=(NetcdfFile&&) = delete;
  NetcdfFile(const NetcdfFile&) = delete;
  NetcdfFile& operator=(const NetcdfFile&) = delete;
  ~NetcdfFile();

  /// The path as messages show it.
  const std::string& path() const { return shown_; }
  /// Closes the file, with the status checked (for a written file: its data reach the disk).
  void close();

  // --- inquiry ---------------------------------------------------------------------------
  /// Every variable of the root group, in the file's order.
  std::vector<NcVariable> variables() const;
  NcDimension dimension(int id) const;
  /// Attribute `name` of `variable`, if it has one.
  std::optional<NcAttribute> find_attribute(const NcVariable& variable, const std::string& name) const;
  /// A text attribute (NC_CHAR, or NC_STRING with several strings joined by blanks),
  /// trailing NULs and blanks removed; nullopt when absent, IoError naming the attribute
  /// when it is numeric.
  std::optional<std::string> text_attribute(const NcVariable& variable, const std::string& name) const;
  /// A numeric attribute's values, converted to double; nullopt when absent, IoError naming
  /// the attribute when it is text.
  std::optional<std::vector<double>> numeric_attribute(const NcVariable& variable, const std::string& name) const;
  /// Values start[d] .. start[d] + count[d] - 1 along each dimension, converted to double,
  /// into `out` (product of count values, last dimension fastest).
  void read(const NcVariable& variable, const std::vector<std::size_t>& start, const std::vector<std::size_t>& count,
            double* out) const;

  // --- definition and writing (files from create()) ---------------------------------------
  /// A dimension of `length`, or the unlimited one for length 0.
  int define_dimension(const std::string& name, std::size_t length);
  NcVariable define_variable(const std::string& name, nc_type type, const std::vector<int>& dimensions);
  /// Chunked storage with the given chunk sizes, shuffled and deflated at `level` (1-9).
  void define_compression(const NcVariable& variable, const std::vector<std::size_t>& chunks, int level);
  void put_text_attribute(const NcVariable& variable, const std::string& name, const std::string& value);
  void put_double_attribute(const NcVariable& variable, const std::string& name, double value);
  /// Leaves define mode.
  void end_definitions();
  void write(const NcVariable& variable, const std::vector<std::size_t>& start, const std::vector<std::size_t>& count,
             const double* values);

  /// The variable standing for global attributes.
  static NcVariable global() { return {}; }

private:
  NetcdfFile(std::unique_lock<std::recursive_mutex> lock, std::string shown, bool writing);
  void check(int status, std::string_view what, const NcVariable& variable) const;
  void check(int status, std::string_view what) const;

  std::unique_lock<std::recursive_mutex> lock_;
  std::string shown_;
  int ncid_ = -1;
  bool writing_ = false;
};

}  // namespace partrans::io::detail
