#include "detail/netcdf_call.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <utility>

#include <fmt/format.h>

#include "partrans/core/error.hpp"

namespace partrans::io::detail {

namespace {

namespace fs = std::filesystem;

std::recursive_mutex& library_mutex() {
  static std::recursive_mutex mutex;
  return mutex;
}

std::string_view hint(int status) {
  switch (status) {
    case NC_ENOTNC: return " (not a NetCDF file?)";
    case NC_EHDFERR: return " (a damaged or truncated NetCDF-4/HDF5 file?)";
    default: return "";
  }
}

std::uint64_t type_size(std::uint32_t type) {
  switch (type) {
    case NC_BYTE: case NC_CHAR: case NC_UBYTE: return 1;
    case NC_SHORT: case NC_USHORT: return 2;
    case NC_INT: case NC_FLOAT: case NC_UINT: return 4;
    case NC_DOUBLE: case NC_INT64: case NC_UINT64: return 8;
    default: return 0;
  }
}

std::uint64_t padded(std::uint64_t bytes) { return (bytes + 3) / 4 * 4; }

/// Big-endian reads through the header of a classic file (CDF-1, -2 or -5): counts (NON_NEG)
/// are 8 bytes in CDF-5, offsets 8 bytes in CDF-2 and CDF-5, tags and types always 4.
class ClassicHeader {
public:
  ClassicHeader(const std::string& path, std::uint64_t file_size) : in_(path, std::ios::binary), size_(file_size) {}

  bool good() const { return static_cast<bool>(in_); }
  int version() const { return version_; }

  bool read_magic() {
    std::array<char, 4> magic{};
    in_.read(magic.data(), 4);
    if (!in_ || magic[0] != 'C' || magic[1] != 'D' || magic[2] != 'F') return false;
    version_ = magic[3];
    return version_ == 1 || version_ == 2 || version_ == 5;
  }
  std::uint64_t u32() { return big_endian(4); }
  std::uint64_t count() { return big_endian(version_ == 5 ? 8 : 4); }
  std::uint64_t offset() { return big_endian(version_ == 1 ? 4 : 8); }
  /// A count no larger than the file could hold (a garbled header otherwise).
  bool plausible(std::uint64_t n) const { return n <= size_; }
  void skip(std::uint64_t bytes) {
    if (!plausible(bytes)) in_.setstate(std::ios::failbit);
    else in_.seekg(static_cast<std::streamoff>(bytes), std::ios::cur);
  }
  std::string name() {
    const std::uint64_t n = count();
    if (!in_ || !plausible(n)) {
      in_.setstate(std::ios::failbit);
      return {};
    }
    std::string s(static_cast<std::size_t>(n), '\0');
    in_.read(s.data(), static_cast<std::streamsize>(n));
    skip(padded(n) - n);
    return s;
  }
  /// An attribute list (global or of a variable): skipped.
  void skip_attributes() {
    const std::uint64_t tag = u32(), n = count();
    if (tag != 0 && tag != 0x0C) in_.setstate(std::ios::failbit);
    for (std::uint64_t a = 0; a < n && in_; ++a) {
      name();
      const std::uint64_t type = u32(), values = count();
      if (type_size(static_cast<std::uint32_t>(type)) == 0 || !plausible(values)) in_.setstate(std::ios::failbit);
      else skip(padded(values * type_size(static_cast<std::uint32_t>(type))));
    }
  }

private:
  std::uint64_t big_endian(int bytes) {
    std::array<unsigned char, 8> b{};
    in_.read(reinterpret_cast<char*>(b.data()), bytes);
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = v << 8 | b[static_cast<std::size_t>(i)];
    return in_ ? v : 0;
  }

  std::ifstream in_;
  std::uint64_t size_;
  int version_ = 0;
};

struct DataEnd {
  std::uint64_t end = 0;
  std::string variable;
};

/// Where the data of a classic file end (the largest begin offset plus data size over its
/// variables, the last record included), from the header as the format specification lays it
/// out; nullopt when the header cannot be parsed or the number of records is indeterminate
/// (streaming).
std::optional<DataEnd> classic_data_end(const std::string& path, std::uint64_t file_size) {
  ClassicHeader h(path, file_size);
  if (!h.read_magic()) return std::nullopt;
  const std::uint64_t numrecs = h.count();
  if (numrecs == (h.version() == 5 ? ~std::uint64_t{0} : 0xFFFFFFFFu)) return std::nullopt;

  std::vector<std::uint64_t> lengths;
  std::optional<std::uint64_t> record_dim;
  const std::uint64_t dim_tag = h.u32(), dims = h.count();
  if (!h.good() || (dim_tag != 0 && dim_tag != 0x0A) || !h.plausible(dims)) return std::nullopt;
  for (std::uint64_t d = 0; d < dims && h.good(); ++d) {
    h.name();
    lengths.push_back(h.count());
    if (lengths.back() == 0) record_dim = d;
  }
  h.skip_attributes();

  struct Var {
    std::string name;
    bool record = false;
    std::uint64_t bytes = 0;  // all of it, or one record's
    std::uint64_t begin = 0;
  };
  std::vector<Var> vars;
  const std::uint64_t var_tag = h.u32(), nvars = h.count();
  if (!h.good() || (var_tag != 0 && var_tag != 0x0B) || !h.plausible(nvars)) return std::nullopt;
  for (std::uint64_t v = 0; v < nvars && h.good(); ++v) {
    Var var;
    var.name = h.name();
    const std::uint64_t ndims = h.count();
    if (!h.plausible(ndims)) return std::nullopt;
    std::uint64_t elements = 1;
    for (std::uint64_t d = 0; d < ndims && h.good(); ++d) {
      const std::uint64_t id = h.count();
      if (id >= lengths.size()) return std::nullopt;
      if (d == 0 && record_dim && id == *record_dim) var.record = true;
      else elements *= lengths[static_cast<std::size_t>(id)];
    }
    h.skip_attributes();
    const std::uint64_t type = h.u32();
    h.count();  // vsize: recomputed, as it saturates for large variables
    var.begin = h.offset();
    var.bytes = elements * type_size(static_cast<std::uint32_t>(type));
    if (type_size(static_cast<std::uint32_t>(type)) == 0) return std::nullopt;
    vars.push_back(std::move(var));
  }
  if (!h.good()) return std::nullopt;

  // Records interleave the record variables, each padded to 4 bytes unless there is one.
  const auto record_vars = std::count_if(vars.begin(), vars.end(), [](const Var& v) { return v.record; });
  std::uint64_t record_size = 0;
  for (const Var& v : vars)
    if (v.record) record_size += record_vars == 1 ? v.bytes : padded(v.bytes);
  DataEnd out;
  for (const Var& v : vars) {
    if (v.record && numrecs == 0) continue;
    const std::uint64_t end = v.begin + (v.record ? (numrecs - 1) * record_size : 0) + v.bytes;
    if (end > out.end) out = {end, v.name};
  }
  return out;
}

}  // namespace

void netcdf_check(int status, const std::string& path, std::string_view what, std::string_view variable) {
  if (status == NC_NOERR) return;
  throw IoError(fmt::format("{}: {}{}: {}{}", path, what,
                            variable.empty() ? std::string() : fmt::format(" (variable '{}')", variable),
                            nc_strerror(status), hint(status)));
}

NetcdfFile::NetcdfFile(std::unique_lock<std::recursive_mutex> lock, std::string shown, bool writing)
    : lock_(std::move(lock)), shown_(std::move(shown)), writing_(writing) {}

NetcdfFile::NetcdfFile(NetcdfFile&& other) noexcept
    : lock_(std::move(other.lock_)), shown_(std::move(other.shown_)), ncid_(std::exchange(other.ncid_, -1)),
      writing_(other.writing_) {}

NetcdfFile::~NetcdfFile() {
  if (ncid_ < 0) return;
  if (writing_) nc_abort(ncid_);
  else nc_close(ncid_);
}

NetcdfFile NetcdfFile::open(const std::string& path) {
  std::error_code ec;
  PARTRANS_REQUIRE(!fs::is_directory(path, ec), IoError, path + ": cannot open file (it is a folder)");
  NetcdfFile file(std::unique_lock<std::recursive_mutex>{library_mutex()}, path, false);
  int ncid = -1;
  file.check(nc_open(path.c_str(), NC_NOWRITE, &ncid), "opening the file");
  file.ncid_ = ncid;

  int format = 0;
  file.check(nc_inq_format(ncid, &format), "inquiring the file format");
  if (format == NC_FORMAT_CLASSIC || format == NC_FORMAT_64BIT_OFFSET || format == NC_FORMAT_64BIT_DATA) {
    const std::uint64_t size = fs::file_size(path, ec);
    if (!ec)
      if (const auto end = classic_data_end(path, size); end && end->end > size)
        throw IoError(fmt::format("{}: truncated file: its header places the data of variable '{}' up to byte {}, "
                                  "but the file has {} bytes",
                                  path, end->variable, end->end, size));
  }
  return file;
}

NetcdfFile NetcdfFile::create(const std::string& path, const std::string& shown) {
  NetcdfFile file(std::unique_lock<std::recursive_mutex>{library_mutex()}, shown, true);
  int ncid = -1;
  file.check(nc_create(path.c_str(), NC_CLOBBER | NC_NETCDF4, &ncid), "creating the file");
  file.ncid_ = ncid;
  return file;
}

void NetcdfFile::close() {
  if (ncid_ < 0) return;
  const int status = nc_close(std::exchange(ncid_, -1));
  check(status, "closing the file");
}

void NetcdfFile::check(int status, std::string_view what, const NcVariable& variable) const {
  netcdf_check(status, shown_, what, variable.name);
}

void NetcdfFile::check(int status, std::string_view what) const { netcdf_check(status, shown_, what); }

std::vector<NcVariable> NetcdfFile::variables() const {
  int count = 0;
  check(nc_inq_nvars(ncid_, &count), "counting the variables");
  std::vector<NcVariable> out;
  for (int id = 0; id < count; ++id) {
    NcVariable v;
    v.id = id;
    std::array<char, NC_MAX_NAME + 1> name{};
    int ndims = 0;
    check(nc_inq_varndims(ncid_, id, &ndims), fmt::format("inquiring variable number {}", id));
    v.dimensions.resize(static_cast<std::size_t>(ndims));
    int attributes = 0;
    check(nc_inq_var(ncid_, id, name.data(), &v.type, &ndims, v.dimensions.data(), &attributes),
          fmt::format("inquiring variable number {}", id));
    v.name = name.data();
    out.push_back(std::move(v));
  }
  return out;
}

NcDimension NetcdfFile::dimension(int id) const {
  NcDimension d;
  d.id = id;
  std::array<char, NC_MAX_NAME + 1> name{};
  check(nc_inq_dim(ncid_, id, name.data(), &d.length), fmt::format("inquiring dimension number {}", id));
  d.name = name.data();
  return d;
}

std::optional<NcAttribute> NetcdfFile::find_attribute(const NcVariable& variable, const std::string& name) const {
  NcAttribute a;
  const int status = nc_inq_att(ncid_, variable.id, name.c_str(), &a.type, &a.length);
  if (status == NC_ENOTATT) return std::nullopt;
  check(status, fmt::format("inquiring attribute '{}'", name), variable);
  return a;
}

std::optional<std::string> NetcdfFile::text_attribute(const NcVariable& variable, const std::string& name) const {
  const auto a = find_attribute(variable, name);
  if (!a) return std::nullopt;
  const std::string what = fmt::format("reading attribute '{}'", name);
  std::string text;
  if (a->type == NC_CHAR) {
    text.resize(a->length);
    check(nc_get_att_text(ncid_, variable.id, name.c_str(), text.data()), what, variable);
  } else if (a->type == NC_STRING) {
    std::vector<char*> strings(a->length, nullptr);
    const int status = nc_get_att_string(ncid_, variable.id, name.c_str(), strings.data());
    if (status == NC_NOERR) {
      for (const char* s : strings) text += (text.empty() ? "" : " ") + std::string(s ? s : "");
      nc_free_string(strings.size(), strings.data());
    }
    check(status, what, variable);
  } else {
    throw IoError(fmt::format("{}: attribute '{}'{} is numeric; expected text", shown_, name,
                              variable.name.empty() ? std::string() : fmt::format(" of variable '{}'", variable.name)));
  }
  const auto last = text.find_last_not_of(std::string_view(" \t\r\n\0", 5));
  text.erase(last == std::string::npos ? 0 : last + 1);
  return text;
}

std::optional<std::vector<double>> NetcdfFile::numeric_attribute(const NcVariable& variable,
                                                                 const std::string& name) const {
  const auto a = find_attribute(variable, name);
  if (!a) return std::nullopt;
  if (a->text() || a->type < NC_BYTE || a->type > NC_UINT64)
    throw IoError(fmt::format("{}: attribute '{}'{} is not numeric; expected a number", shown_, name,
                              variable.name.empty() ? std::string() : fmt::format(" of variable '{}'", variable.name)));
  std::vector<double> values(a->length);
  check(nc_get_att_double(ncid_, variable.id, name.c_str(), values.data()), fmt::format("reading attribute '{}'", name),
        variable);
  return values;
}

void NetcdfFile::read(const NcVariable& variable, const std::vector<std::size_t>& start,
                      const std::vector<std::size_t>& count, double* out) const {
  check(nc_get_vara_double(ncid_, variable.id, start.data(), count.data(), out), "reading the data", variable);
}

int NetcdfFile::define_dimension(const std::string& name, std::size_t length) {
  int id = -1;
  check(nc_def_dim(ncid_, name.c_str(), length == 0 ? NC_UNLIMITED : length, &id),
        fmt::format("defining dimension '{}'", name));
  return id;
}

NcVariable NetcdfFile::define_variable(const std::string& name, nc_type type, const std::vector<int>& dimensions) {
  NcVariable v;
  v.name = name;
  v.type = type;
  v.dimensions = dimensions;
  check(nc_def_var(ncid_, name.c_str(), type, static_cast<int>(dimensions.size()), dimensions.data(), &v.id),
        "defining the variable", v);
  return v;
}

void NetcdfFile::define_compression(const NcVariable& variable, const std::vector<std::size_t>& chunks, int level) {
  check(nc_def_var_chunking(ncid_, variable.id, NC_CHUNKED, chunks.data()), "defining the chunks", variable);
  check(nc_def_var_deflate(ncid_, variable.id, 1, 1, level), "defining the compression", variable);
}

void NetcdfFile::put_text_attribute(const NcVariable& variable, const std::string& name, const std::string& value) {
  check(nc_put_att_text(ncid_, variable.id, name.c_str(), value.size(), value.data()),
        fmt::format("writing attribute '{}'", name), variable);
}

void NetcdfFile::put_double_attribute(const NcVariable& variable, const std::string& name, double value) {
  check(nc_put_att_double(ncid_, variable.id, name.c_str(), NC_DOUBLE, 1, &value),
        fmt::format("writing attribute '{}'", name), variable);
}

void NetcdfFile::end_definitions() { check(nc_enddef(ncid_), "leaving define mode"); }

void NetcdfFile::write(const NcVariable& variable, const std::vector<std::size_t>& start,
                       const std::vector<std::size_t>& count, const double* values) {
  check(nc_put_vara_double(ncid_, variable.id, start.data(), count.data(), values), "writing the data", variable);
}

}  // namespace partrans::io::detail
