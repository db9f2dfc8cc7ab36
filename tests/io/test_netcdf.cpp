#include "partrans/io/netcdf_reader.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netcdf.h>

#include "partrans/core/error.hpp"
#include "temp_folder.hpp"

namespace fs = std::filesystem;
using namespace partrans;
using partrans::io::netcdf_dimension;
using partrans::io::NetcdfVariables;
using partrans::io::read_netcdf;
using partrans::io::VectorFieldData;
using partrans::io::write_netcdf;
using partrans::io::testing::TempFolder;
using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

namespace {

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

void ok(int status) {
  if (status != NC_NOERR) throw std::runtime_error(std::string("NetCDF C API in the test: ") + nc_strerror(status));
}

/// A file written directly with the NetCDF C API, to exercise the reader independently of
/// write_netcdf. `format` is a creation mode: NC_NETCDF4, or 0 for classic CDF-1.
class CFile {
public:
  explicit CFile(const std::string& path, int format = NC_NETCDF4) { ok(nc_create(path.c_str(), NC_CLOBBER | format, &id_)); }
  ~CFile() {
    if (id_ >= 0) nc_close(id_);
  }
  CFile(const CFile&) = delete;
  CFile& operator=(const CFile&) = delete;

  int dim(const char* name, std::size_t length) {
    int d = -1;
    ok(nc_def_dim(id_, name, length, &d));
    return d;
  }
  int var(const char* name, nc_type type, const std::vector<int>& dims) {
    int v = -1;
    ok(nc_def_var(id_, name, type, static_cast<int>(dims.size()), dims.data(), &v));
    return v;
  }
  void text(int var, const char* name, const std::string& value) {
    ok(nc_put_att_text(id_, var, name, value.size(), value.data()));
  }
  /// A numeric attribute of type `type`, from doubles.
  void number(int var, const char* name, nc_type type, const std::vector<double>& values) {
    ok(nc_put_att_double(id_, var, name, type, values.size(), values.data()));
  }
  void end() { ok(nc_enddef(id_)); }
  /// All values of `var`, converted to its type by the library.
  void put(int var, const std::vector<double>& values) { ok(nc_put_var_double(id_, var, values.data())); }
  /// Hyperslabs: count[d] values from start[d] along each dimension (record variables
  /// need them: put_var writes the records present, none in a fresh file).
  void put_float(int var, const std::vector<std::size_t>& start, const std::vector<std::size_t>& count,
                 const std::vector<float>& values) {
    ok(nc_put_vara_float(id_, var, start.data(), count.data(), values.data()));
  }
  void put_short(int var, const std::vector<std::size_t>& start, const std::vector<std::size_t>& count,
                 const std::vector<short>& values) {
    ok(nc_put_vara_short(id_, var, start.data(), count.data(), values.data()));
  }
  void put(int var, const std::vector<std::size_t>& start, const std::vector<std::size_t>& count,
           const std::vector<double>& values) {
    ok(nc_put_vara_double(id_, var, start.data(), count.data(), values.data()));
  }
  void close() {
    ok(nc_close(id_));
    id_ = -1;
  }

private:
  int id_ = -1;
};

/// Stretched axis: node i at start + 0.1 i + 0.05 i^2 (not uniform).
Axis stretched(double start, int count) {
  std::vector<double> nodes;
  for (int i = 0; i < count; ++i) nodes.push_back(start + 0.1 * i + 0.05 * i * i);
  return Axis::from_nodes(nodes);
}

template <int D>
Grid<D> rectilinear_grid() {
  std::array<Axis, D> axes;
  for (int a = 0; a < D; ++a) axes[a] = stretched(0.3 * a - 1, 4 + a);
  return Grid<D>(axes);
}

/// Snapshot k: awkward values, nodes n with (n + k) % 5 == 0 invalid.
template <int D>
VectorFieldData<D> snapshot(const Grid<D>& grid, int k, std::optional<double> time) {
  VectorFieldData<D> s;
  s.grid = grid;
  const std::size_t nodes = grid.node_count();
  s.values.resize(nodes * D);
  s.valid.assign(nodes, 1);
  for (std::size_t n = 0; n < nodes; ++n) {
    for (int c = 0; c < D; ++c) s.values[n * D + c] = std::sin(0.37 * double(n) + c + k) * 1e3 + 1.0 / 3.0;
    if ((n + std::size_t(k)) % 5 == 0) {
      s.valid[n] = 0;
      ++s.invalid.fill_value;
      for (int c = 0; c < D; ++c) s.values[n * D + c] = not_a_number;
    }
  }
  s.length_unit = "mm";
  s.velocity_unit = "mm/s";
  s.time = time;
  s.time_unit = time ? "s" : "";
  return s;
}

template <int D>
void expect_same_field(const VectorFieldData<D>& read, const VectorFieldData<D>& written) {
  for (int a = 0; a < D; ++a) EXPECT_EQ(read.grid.axis(a).nodes(), written.grid.axis(a).nodes()) << "axis " << a;
  EXPECT_EQ(read.valid, written.valid);
  ASSERT_EQ(read.values.size(), written.values.size());
  for (std::size_t i = 0; i < written.values.size(); ++i) {
    if (written.valid[i / D]) EXPECT_EQ(read.values[i], written.values[i]) << "value " << i;  // exactly: doubles
    else EXPECT_TRUE(std::isnan(read.values[i])) << "value " << i;
  }
  EXPECT_EQ(read.invalid.fill_value, written.invalid.fill_value);
  EXPECT_EQ(read.invalid.non_finite, 0u);
  EXPECT_EQ(read.length_unit, written.length_unit);
  EXPECT_EQ(read.velocity_unit, written.velocity_unit);
  EXPECT_EQ(read.time, written.time);
  EXPECT_EQ(read.time_unit, written.time_unit);
  EXPECT_EQ(read.format, "NetCDF (CF)");
}

std::string text_attribute(int ncid, int var, const char* name) {
  std::size_t length = 0;
  ok(nc_inq_attlen(ncid, var, name, &length));
  std::string s(length, '\0');
  ok(nc_get_att_text(ncid, var, name, s.data()));
  return s;
}

/// A 2D (y, x) file: x = 0..nx-1, y = 0..ny-1 unless given, u = i + 10 j, v = -u (file order).
struct Plain2D {
  std::vector<double> x{0, 1, 2}, y{0, 1, 2, 3};
  std::string u_dims = "yx";
  bool with_v = true;
  std::string u_units = "m/s", v_units = "m/s";
  std::string x_units, y_units;
  std::optional<double> scalar_time;  // a 0-D time variable
};

void write_plain_2d(const std::string& path, const Plain2D& p) {
  CFile f(path);
  const int dx = f.dim("x", p.x.size()), dy = f.dim("y", p.y.size());
  const int x = f.var("x", NC_DOUBLE, {dx}), y = f.var("y", NC_DOUBLE, {dy});
  const std::vector<int> dims = p.u_dims == "yx" ? std::vector<int>{dy, dx} : std::vector<int>{dx, dy};
  const int u = f.var("u", NC_DOUBLE, dims);
  const int v = p.with_v ? f.var("v", NC_DOUBLE, dims) : -1;
  if (!p.u_units.empty()) f.text(u, "units", p.u_units);
  if (!p.x_units.empty()) f.text(x, "units", p.x_units);
  if (!p.y_units.empty()) f.text(y, "units", p.y_units);
  const int t = p.scalar_time ? f.var("time", NC_DOUBLE, {}) : -1;
  if (p.scalar_time) f.text(t, "units", "days since 2001-02-03");
  if (p.with_v && !p.v_units.empty()) f.text(v, "units", p.v_units);
  f.end();
  f.put(x, p.x);
  f.put(y, p.y);
  if (p.scalar_time) f.put(t, {*p.scalar_time});
  std::vector<double> uu(p.x.size() * p.y.size());
  for (std::size_t n = 0; n < uu.size(); ++n) uu[n] = double(n % p.x.size()) + 10.0 * double(n / p.x.size());
  f.put(u, uu);
  for (auto& value : uu) value = -value;
  if (p.with_v) f.put(v, uu);
  f.close();
}

void truncate_to_half(const std::string& path) { fs::resize_file(path, fs::file_size(path) / 2); }

}  // namespace

// --- round trips through write_netcdf ---------------------------------------------------

template <class Dim>
class NetcdfRoundTrip : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 2>, std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(NetcdfRoundTrip, Dims);

TYPED_TEST(NetcdfRoundTrip, SeveralTimeStepsOnARectilinearGridWithInvalidNodes) {
  constexpr int D = TypeParam::value;
  TempFolder dir;
  const auto grid = rectilinear_grid<D>();
  ASSERT_FALSE(grid.is_uniform());
  const std::vector<VectorFieldData<D>> written{snapshot<D>(grid, 0, 0.5), snapshot<D>(grid, 1, 1.0),
                                                snapshot<D>(grid, 2, 2.5)};
  const std::string path = dir.file("field.nc");
  write_netcdf<D>(path, written, "round trip");
  EXPECT_THAT(dir.entries(), ElementsAre("field.nc"));  // no temporary left

  EXPECT_EQ(netcdf_dimension(path), D);
  const auto read = read_netcdf<D>(path);
  ASSERT_EQ(read.size(), written.size());
  for (std::size_t k = 0; k < read.size(); ++k) {
    SCOPED_TRACE(::testing::Message() << "time step " << k);
    ASSERT_GT(written[k].invalid.fill_value, 0u);
    expect_same_field(read[k], written[k]);
    EXPECT_FALSE(read[k].grid.is_uniform());
    EXPECT_THAT(read[k].source, AllOf(HasSubstr(path), HasSubstr("time step " + std::to_string(k) + " of 3")));
  }
}

TYPED_TEST(NetcdfRoundTrip, SnapshotWithoutTimeOnAUniformGrid) {
  constexpr int D = TypeParam::value;
  TempFolder dir;
  Box<D> box;
  std::array<std::size_t, D> shape{};
  for (int a = 0; a < D; ++a) {
    box.lower[a] = -1.0 / 3.0;
    box.upper[a] = 2.0 + a;
    shape[a] = std::size_t(3 + a);
  }
  const auto grid = Grid<D>::uniform(box, shape);
  auto s = snapshot<D>(grid, 1, std::nullopt);
  s.length_unit.clear();
  s.velocity_unit.clear();
  const std::string path = dir.file("one.nc");
  write_netcdf<D>(path, {s});
  const auto read = read_netcdf<D>(path);
  ASSERT_EQ(read.size(), 1u);
  expect_same_field(read[0], s);
  EXPECT_TRUE(read[0].grid.is_uniform());
  EXPECT_FALSE(read[0].time.has_value());
}

TEST(WriteNetcdf, FileFollowsCfWithFillValuesAtInvalidNodes) {
  TempFolder dir;
  const auto grid = rectilinear_grid<3>();
  const auto s = snapshot<3>(grid, 0, 10.0);
  const std::string path = dir.file("cf.nc");
  write_netcdf<3>(path, {s}, "a title");

  int ncid = -1;
  ok(nc_open(path.c_str(), NC_NOWRITE, &ncid));
  EXPECT_EQ(text_attribute(ncid, NC_GLOBAL, "Conventions"), "CF-1.8");
  EXPECT_EQ(text_attribute(ncid, NC_GLOBAL, "title"), "a title");
  const char* names[] = {"x", "y", "z", "time"};
  const char* axes[] = {"X", "Y", "Z", "T"};
  for (int a = 0; a < 4; ++a) {
    int var = -1;
    ok(nc_inq_varid(ncid, names[a], &var));
    EXPECT_EQ(text_attribute(ncid, var, "axis"), axes[a]) << names[a];
    EXPECT_EQ(text_attribute(ncid, var, "units"), a < 3 ? "mm" : "s") << names[a];
  }
  int u = -1;
  ok(nc_inq_varid(ncid, "u", &u));
  int ndims = 0, dims[NC_MAX_VAR_DIMS];
  ok(nc_inq_var(ncid, u, nullptr, nullptr, &ndims, dims, nullptr));
  std::vector<std::string> dim_names;
  for (int d = 0; d < ndims; ++d) {
    char name[NC_MAX_NAME + 1];
    ok(nc_inq_dimname(ncid, dims[d], name));
    dim_names.emplace_back(name);
  }
  EXPECT_THAT(dim_names, ElementsAre("time", "z", "y", "x"));
  EXPECT_EQ(text_attribute(ncid, u, "units"), "mm/s");
  double fill = 0;
  ok(nc_get_att_double(ncid, u, "_FillValue", &fill));
  EXPECT_EQ(fill, NC_FILL_DOUBLE);
  std::vector<double> values(grid.node_count());
  ok(nc_get_var_double(ncid, u, values.data()));
  for (std::size_t n = 0; n < values.size(); ++n)
    EXPECT_EQ(values[n], s.valid[n] ? s.values[3 * n] : NC_FILL_DOUBLE) << "node " << n;
  ok(nc_close(ncid));
}

TEST(WriteNetcdf, InconsistentSnapshotsAreInputErrorsAndWriteNothing) {
  TempFolder dir;
  const std::string path = dir.file("bad.nc");
  const auto grid = rectilinear_grid<2>();
  EXPECT_THAT([&] { write_netcdf<2>(path, {}); },
              ThrowsMessage<InputError>(AllOf(HasSubstr(path), HasSubstr("at least one snapshot"))));
  const auto other = Grid<2>({grid.axis(0), stretched(0.5, 5)});
  EXPECT_THAT([&] { write_netcdf<2>(path, {snapshot<2>(grid, 0, 0.0), snapshot<2>(other, 1, 1.0)}); },
              ThrowsMessage<InputError>(HasSubstr("snapshot 1 has other y coordinates")));
  EXPECT_THAT([&] { write_netcdf<2>(path, {snapshot<2>(grid, 0, 1.0), snapshot<2>(grid, 1, 1.0)}); },
              ThrowsMessage<InputError>(HasSubstr("strictly increasing")));
  EXPECT_THAT([&] { write_netcdf<2>(path, {snapshot<2>(grid, 0, 1.0), snapshot<2>(grid, 1, std::nullopt)}); },
              ThrowsMessage<InputError>(HasSubstr("snapshot 1 has no time, snapshot 0 has one")));
  auto s = snapshot<2>(grid, 0, std::nullopt);
  s.values[2 * 1] = not_a_number;  // node 1 stays valid
  EXPECT_THAT([&] { write_netcdf<2>(path, {s}); },
              ThrowsMessage<InputError>(HasSubstr("node 1 is marked valid but component 0 is nan")));
  EXPECT_TRUE(dir.entries().empty());
}

// --- files written with the NetCDF C API --------------------------------------------------

TEST(ReadNetcdf, FloatVariablesInTimeZYXWithFillValuesAndNaNInAClassicFile) {
  TempFolder dir;
  const std::string path = dir.file("float.nc");
  const std::size_t nt = 2, nz = 2, ny = 3, nx = 4, nodes = nx * ny * nz;
  {
    CFile f(path, 0);  // CDF-1
    const int dt = f.dim("time", NC_UNLIMITED), dz = f.dim("z", nz), dy = f.dim("y", ny), dx = f.dim("x", nx);
    const int t = f.var("time", NC_DOUBLE, {dt}), z = f.var("z", NC_FLOAT, {dz}), y = f.var("y", NC_FLOAT, {dy}),
              x = f.var("x", NC_FLOAT, {dx});
    f.text(t, "units", "seconds since 2024-01-01 00:00:00");
    for (int c : {x, y, z}) f.text(c, "units", "m");
    std::vector<int> uvw;
    for (const char* name : {"u", "v", "w"}) {
      uvw.push_back(f.var(name, NC_FLOAT, {dt, dz, dy, dx}));
      f.number(uvw.back(), "_FillValue", NC_FLOAT, {-999.0});
      f.text(uvw.back(), "units", "m s-1");
    }
    f.end();
    f.put(t, {0}, {2}, {0, 60});
    f.put(z, {-1, 1});
    f.put(y, {0, 0.5, 1});
    f.put(x, {0, 1, 2, 4});
    for (int c = 0; c < 3; ++c) {
      std::vector<float> values(nt * nodes);
      for (std::size_t i = 0; i < values.size(); ++i) values[i] = float(0.1 * double(i) + c);
      if (c == 0) values[5] = -999.0f;                                    // step 0, node 5
      if (c == 2) values[nodes + 7] = std::numeric_limits<float>::quiet_NaN();  // step 1, node 7
      if (c == 1) values[nodes + 7] = -999.0f;  // the same node: counted once, for v's reason
      f.put_float(uvw[std::size_t(c)], {0, 0, 0, 0}, {nt, nz, ny, nx}, values);
    }
    f.close();
  }
  EXPECT_EQ(netcdf_dimension(path), 3);
  const auto read = read_netcdf<3>(path);
  ASSERT_EQ(read.size(), nt);
  for (std::size_t k = 0; k < nt; ++k) {
    const auto& s = read[k];
    EXPECT_THAT(s.grid.axis(0).nodes(), ElementsAre(0, 1, 2, 4));
    EXPECT_THAT(s.grid.axis(2).nodes(), ElementsAre(-1, 1));
    EXPECT_EQ(s.time, k == 0 ? 0.0 : 60.0);
    EXPECT_EQ(s.time_unit, "seconds since 2024-01-01 00:00:00");
    EXPECT_EQ(s.length_unit, "m");
    EXPECT_EQ(s.velocity_unit, "m s-1");
    const std::size_t bad = k == 0 ? 5 : 7;
    for (std::size_t n = 0; n < nodes; ++n) {
      EXPECT_EQ(s.valid[n], n == bad ? 0 : 1) << "step " << k << " node " << n;
      for (int c = 0; c < 3; ++c) {
        if (n == bad) EXPECT_TRUE(std::isnan(s.values[3 * n + c]));
        else EXPECT_EQ(s.values[3 * n + c], double(float(0.1 * double(k * nodes + n) + c)));
      }
    }
    EXPECT_EQ(s.invalid.fill_value, 1u) << "step " << k;  // step 1: v's fill comes before w's NaN
    EXPECT_EQ(s.invalid.non_finite, 0u);
  }
}

TEST(ReadNetcdf, NaNIsNonFiniteDefaultFillAndValidRangeAreMissing) {
  TempFolder dir;
  const std::string path = dir.file("nan.nc");
  {
    CFile f(path);
    const int dy = f.dim("y", 2), dx = f.dim("x", 3);
    const int y = f.var("y", NC_DOUBLE, {dy}), x = f.var("x", NC_DOUBLE, {dx});
    const int u = f.var("u", NC_DOUBLE, {dy, dx}), v = f.var("v", NC_DOUBLE, {dy, dx});
    f.number(u, "valid_range", NC_DOUBLE, {0, 100});
    f.end();
    f.put(y, {0, 1});
    f.put(x, {0, 1, 2});
    f.put(u, {1, not_a_number, 3, 4, 5, 200});
    f.put(v, {1, 2, 3, NC_FILL_DOUBLE, 5, 6});
    f.close();
  }
  const auto read = read_netcdf<2>(path);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_THAT(read[0].valid, ElementsAre(1, 0, 1, 0, 1, 0));
  EXPECT_EQ(read[0].invalid.non_finite, 1u);
  EXPECT_EQ(read[0].invalid.fill_value, 2u);  // v's default fill, u outside valid_range
  EXPECT_TRUE(std::isnan(read[0].values[2 * 3 + 0]));  // u at node 3 too
  EXPECT_EQ(read[0].values[2 * 4 + 1], 5.0);
}

TEST(ReadNetcdf, PackedShortsAreUnpackedAndMissingValuesAreInvalid) {
  TempFolder dir;
  const std::string path = dir.file("packed.nc");
  {
    CFile f(path);
    const int dt = f.dim("time", NC_UNLIMITED), dy = f.dim("y", 2), dx = f.dim("x", 3);
    const int t = f.var("time", NC_DOUBLE, {dt}), y = f.var("y", NC_DOUBLE, {dy}), x = f.var("x", NC_DOUBLE, {dx});
    const int u = f.var("u", NC_SHORT, {dt, dy, dx}), v = f.var("v", NC_SHORT, {dt, dy, dx});
    for (int c : {u, v}) {
      f.number(c, "scale_factor", NC_DOUBLE, {0.01});
      f.number(c, "add_offset", NC_DOUBLE, {5.0});
      f.text(c, "units", "cm/s");
    }
    f.number(u, "_FillValue", NC_SHORT, {-32768});
    f.number(v, "missing_value", NC_SHORT, {-1, 9999});
    f.end();
    f.put(t, {0}, {1}, {3});
    f.put(y, {0, 1});
    f.put(x, {0, 1, 2});
    f.put_short(u, {0, 0, 0}, {1, 2, 3}, {0, 100, -32768, 300, -250, 12});
    f.put_short(v, {0, 0, 0}, {1, 2, 3}, {9999, 1, 2, 3, -1, 5});
    f.close();
  }
  const auto read = read_netcdf<2>(path);
  ASSERT_EQ(read.size(), 1u);
  const auto& s = read[0];
  EXPECT_EQ(s.time, 3.0);
  EXPECT_EQ(s.velocity_unit, "cm/s");
  EXPECT_THAT(s.valid, ElementsAre(0, 1, 0, 1, 0, 1));
  EXPECT_EQ(s.invalid.fill_value, 3u);
  EXPECT_DOUBLE_EQ(s.values[2 * 1 + 0], 100 * 0.01 + 5);
  EXPECT_DOUBLE_EQ(s.values[2 * 1 + 1], 1 * 0.01 + 5);
  EXPECT_DOUBLE_EQ(s.values[2 * 3 + 0], 300 * 0.01 + 5);
  EXPECT_DOUBLE_EQ(s.values[2 * 5 + 0], 12 * 0.01 + 5);
  EXPECT_DOUBLE_EQ(s.values[2 * 5 + 1], 5 * 0.01 + 5);
}

TEST(ReadNetcdf, DecreasingCoordinateIsReversedWithTheData) {
  TempFolder dir;
  const std::string path = dir.file("decreasing.nc");
  Plain2D p;
  p.y = {3, 2, 1, 0};
  write_plain_2d(path, p);
  const auto read = read_netcdf<2>(path);
  ASSERT_EQ(read.size(), 1u);
  const auto& s = read[0];
  EXPECT_THAT(s.grid.axis(1).nodes(), ElementsAre(0, 1, 2, 3));
  EXPECT_THAT(s.grid.axis(0).nodes(), ElementsAre(0, 1, 2));
  for (std::size_t j = 0; j < 4; ++j)
    for (std::size_t i = 0; i < 3; ++i) {
      const std::size_t n = s.grid.linear_index({i, j});
      const double stored = double(i) + 10.0 * double(3 - j);  // file row 3 - j holds y = j
      EXPECT_EQ(s.values[2 * n], stored) << i << "," << j;
      EXPECT_EQ(s.values[2 * n + 1], -stored) << i << "," << j;
    }
}

TEST(ReadNetcdf, CfAttributesFindVariablesWithOtherNames) {
  TempFolder dir;
  const std::string path = dir.file("attributes.nc");
  {
    CFile f(path);
    const int dt = f.dim("t", 1), dz = f.dim("depth", 2), dy = f.dim("north", 2), dx = f.dim("east", 3);
    const int t = f.var("t", NC_DOUBLE, {dt}), z = f.var("depth", NC_DOUBLE, {dz}),
              y = f.var("north", NC_DOUBLE, {dy}), x = f.var("east", NC_DOUBLE, {dx});
    f.text(t, "axis", "T");
    f.text(t, "units", "hours since 2000-01-01");
    f.text(z, "positive", "up");
    f.text(y, "axis", "Y");
    f.text(x, "axis", "x");  // any case
    std::vector<int> vars;
    const char* names[] = {"U1", "U2", "U3"};
    const char* standard[] = {"sea_water_x_velocity", "y_velocity", "upward_air_velocity"};
    for (int c = 0; c < 3; ++c) {
      vars.push_back(f.var(names[c], NC_DOUBLE, {dt, dz, dy, dx}));
      f.text(vars.back(), "standard_name", standard[c]);
    }
    f.var("other", NC_DOUBLE, {dy, dx});  // neither coordinate nor velocity
    f.end();
    f.put(t, {12});
    f.put(z, {0, 10});
    f.put(y, {5, 6});
    f.put(x, {1, 2, 3});
    for (int c = 0; c < 3; ++c) f.put(vars[std::size_t(c)], std::vector<double>(12, c + 1.0));
    f.close();
  }
  EXPECT_EQ(netcdf_dimension(path), 3);
  const auto read = read_netcdf<3>(path);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].time, 12.0);
  EXPECT_EQ(read[0].time_unit, "hours since 2000-01-01");
  EXPECT_THAT(read[0].grid.axis(2).nodes(), ElementsAre(0, 10));
  EXPECT_THAT(read[0].grid.axis(1).nodes(), ElementsAre(5, 6));
  EXPECT_EQ(read[0].values[3 * 7 + 2], 3.0);
  EXPECT_THAT(read[0].source, HasSubstr("'U1', 'U2', 'U3'"));

  // Named explicitly: the same field; a name the caller set is never replaced by attributes.
  NetcdfVariables named{.x = "east", .y = "north", .z = "depth", .time = "t", .u = "U1", .v = "U2", .w = "U3"};
  EXPECT_EQ(read_netcdf<3>(path, named)[0].values, read[0].values);
  EXPECT_THAT([&] { read_netcdf<3>(path, NetcdfVariables{.u = "speed"}); },
              ThrowsMessage<IoError>(AllOf(HasSubstr("no x velocity variable 'speed'; variables present: t, depth"),
                                           Not(HasSubstr("standard_name")))));
}

TEST(ReadNetcdf, TwoDimensionalYXWithoutTime) {
  TempFolder dir;
  const std::string path = dir.file("plain.nc");
  write_plain_2d(path, {});
  EXPECT_EQ(netcdf_dimension(path), 2);
  const auto read = read_netcdf<2>(path);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_FALSE(read[0].time.has_value());
  EXPECT_EQ(read[0].time_unit, "");
  EXPECT_EQ(read[0].length_unit, "");
  EXPECT_EQ(read[0].velocity_unit, "m/s");
  EXPECT_EQ(read[0].source, path + " (variables 'u', 'v')");
  EXPECT_THAT(read[0].grid.shape(), ElementsAre(3, 4));
  EXPECT_EQ(read[0].values[2 * 11], 2 + 30.0);
  EXPECT_EQ(read[0].invalid.total(), 0u);

  Plain2D timed;
  timed.scalar_time = 7;
  write_plain_2d(path, timed);
  const auto at = read_netcdf<2>(path);
  ASSERT_EQ(at.size(), 1u);
  EXPECT_EQ(at[0].time, 7.0);  // a scalar time coordinate times the single snapshot
  EXPECT_EQ(at[0].time_unit, "days since 2001-02-03");
}

TEST(ReadNetcdf, TwoDimensionalFieldWithASingleZLevelInTimeZYX) {
  TempFolder dir;
  const std::string path = dir.file("slice.nc");
  {
    CFile f(path);
    const int dt = f.dim("time", NC_UNLIMITED), dz = f.dim("z", 1), dy = f.dim("y", 2), dx = f.dim("x", 2);
    const int z = f.var("z", NC_DOUBLE, {dz}), y = f.var("y", NC_DOUBLE, {dy}), x = f.var("x", NC_DOUBLE, {dx});
    const int u = f.var("u", NC_DOUBLE, {dt, dz, dy, dx}), v = f.var("v", NC_DOUBLE, {dt, dz, dy, dx});
    const int w = f.var("w", NC_DOUBLE, {dt, dz, dy, dx});
    f.end();
    f.put(z, {0});
    f.put(y, {0, 1});
    f.put(x, {0, 1});
    const std::vector<double> values{1, 2, 3, 4, 5, 6, 7, 8};
    for (int c : {u, v, w}) f.put(c, {0, 0, 0, 0}, {2, 1, 2, 2}, values);
    f.close();
  }
  EXPECT_EQ(netcdf_dimension(path), 2);  // one z value: 2D despite w
  const auto read = read_netcdf<2>(path);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_FALSE(read[1].time.has_value());  // a time dimension without a time variable
  EXPECT_EQ(read[1].values, (std::vector<double>{5, 5, 6, 6, 7, 7, 8, 8}));
  EXPECT_THAT([&] { read_netcdf<3>(path); },
              ThrowsMessage<IoError>(AllOf(HasSubstr(path), HasSubstr("'z' has 1 value; expected at least 2"))));
}

// --- errors -----------------------------------------------------------------------------

TEST(ReadNetcdf, MissingFileNamesTheFileAndTheCause) {
  TempFolder dir;
  const std::string path = dir.file("absent.nc");
  EXPECT_THAT([&] { read_netcdf<2>(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": opening the file: "), HasSubstr("No such file"))));
  EXPECT_THAT([&] { netcdf_dimension(path); }, ThrowsMessage<IoError>(StartsWith(path + ": opening the file")));
  EXPECT_THAT([&] { read_netcdf<2>(dir.path().string()); }, ThrowsMessage<IoError>(HasSubstr("it is a folder")));
}

TEST(ReadNetcdf, TextFileIsNotNetcdf) {
  TempFolder dir;
  const std::string path = dir.file("text.nc");
  std::ofstream(path) << "x,y,u,v\n0,0,1,2\n";
  EXPECT_THAT([&] { read_netcdf<2>(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": opening the file: "), HasSubstr("not a NetCDF file"))));
}

TEST(ReadNetcdf, MissingVelocityListsTheVariablesPresent) {
  TempFolder dir;
  const std::string path = dir.file("no_v.nc");
  Plain2D p;
  p.with_v = false;
  write_plain_2d(path, p);
  EXPECT_THAT([&] { read_netcdf<2>(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": no y velocity variable 'v'"),
                                           HasSubstr("standard_name y_velocity"),
                                           HasSubstr("variables present: x, y, u"))));
  EXPECT_THAT([&] { read_netcdf<3>(path); },
              ThrowsMessage<IoError>(AllOf(HasSubstr("no z coordinate variable 'z'"), HasSubstr("a 3D field needs one"))));
}

TEST(ReadNetcdf, WrongDimensionOrderIsRefused) {
  TempFolder dir;
  const std::string path = dir.file("xy.nc");
  Plain2D p;
  p.u_dims = "xy";
  write_plain_2d(path, p);
  EXPECT_THAT([&] { read_netcdf<2>(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": the velocity variable 'u' has dimensions (x, y)"),
                                           HasSubstr("expected (time, y, x) or (y, x)"), HasSubstr("CF order"))));
}

TEST(ReadNetcdf, NonMonotonicCoordinateNamesTheVariable) {
  TempFolder dir;
  const std::string path = dir.file("zigzag.nc");
  Plain2D p;
  p.x = {0, 1, 0.5};
  write_plain_2d(path, p);
  EXPECT_THAT([&] { read_netcdf<2>(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path), HasSubstr("x coordinate variable 'x' is not strictly "
                                                                       "monotonic (index 2: 0.5 after 1)"))));
}

TEST(ReadNetcdf, DifferentUnitsOnTheComponentsAreRefused) {
  TempFolder dir;
  const std::string path = dir.file("units.nc");
  Plain2D p;
  p.v_units = "cm/s";
  write_plain_2d(path, p);
  EXPECT_THAT([&] { read_netcdf<2>(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path), HasSubstr("different units: 'u' in m/s, 'v' in cm/s"))));
}

TEST(ReadNetcdf, DifferentUnitsOnTheAxesAreRefused) {
  TempFolder dir;
  const std::string path = dir.file("axes.nc");
  Plain2D p;
  p.x_units = "m";
  p.y_units = "km";
  write_plain_2d(path, p);
  EXPECT_THAT([&] { read_netcdf<2>(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path), HasSubstr("different units: 'x' in m, 'y' in km"),
                                           HasSubstr("expected one length unit"))));
}

TEST(ReadNetcdf, AmbiguousAxisAttributesAskForAName) {
  TempFolder dir;
  const std::string path = dir.file("ambiguous.nc");
  {
    CFile f(path);
    const int da = f.dim("xa", 2), db = f.dim("xb", 2), dy = f.dim("y", 2);
    const int xa = f.var("xa", NC_DOUBLE, {da}), xb = f.var("xb", NC_DOUBLE, {db}), y = f.var("y", NC_DOUBLE, {dy});
    f.text(xa, "axis", "X");
    f.text(xb, "axis", "X");
    f.var("u", NC_DOUBLE, {dy, db});
    f.var("v", NC_DOUBLE, {dy, db});
    f.end();
    for (int c : {xa, xb, y}) f.put(c, {0, 1});
    f.close();
  }
  EXPECT_THAT([&] { read_netcdf<2>(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path), HasSubstr("several variables could be the x coordinate "
                                                                       "(axis = \"X\"): 'xa', 'xb'"),
                                           HasSubstr("NetcdfVariables::x"))));
  const auto read = read_netcdf<2>(path, {.x = "xb"});
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].invalid.fill_value, 4u);  // never written: NetCDF's default fill
}

TEST(ReadNetcdf, TextWhereANumberBelongsNamesTheAttribute) {
  TempFolder dir;
  const std::string path = dir.file("text_attribute.nc");
  write_plain_2d(path, {});
  {
    int ncid = -1, u = -1;
    ok(nc_open(path.c_str(), NC_WRITE, &ncid));
    ok(nc_inq_varid(ncid, "u", &u));
    ok(nc_redef(ncid));
    ok(nc_put_att_text(ncid, u, "scale_factor", 3, "0.1"));
    ok(nc_close(ncid));
  }
  EXPECT_THAT([&] { read_netcdf<2>(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path), HasSubstr("attribute 'scale_factor' of variable 'u' is "
                                                                       "not numeric"))));
}

TEST(ReadNetcdf, ThreeDimensionalFieldIsNotReadAsTwoDimensional) {
  TempFolder dir;
  const std::string path = dir.file("3d.nc");
  write_netcdf<3>(path, {snapshot<3>(rectilinear_grid<3>(), 0, 0.0)});
  EXPECT_THAT([&] { read_netcdf<2>(path); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path), HasSubstr("the field is 3D"))));
}

TEST(ReadNetcdf, TruncatedFilesNameTheFile) {
  TempFolder dir;
  // NetCDF-4, from write_netcdf: HDF5 notices.
  const std::string ours = dir.file("ours.nc");
  write_netcdf<3>(ours, {snapshot<3>(rectilinear_grid<3>(), 0, 0.0), snapshot<3>(rectilinear_grid<3>(), 1, 1.0)});
  ASSERT_EQ(read_netcdf<3>(ours).size(), 2u);
  truncate_to_half(ours);
  EXPECT_THAT([&] { read_netcdf<3>(ours); }, ThrowsMessage<IoError>(StartsWith(ours + ": ")));
  EXPECT_THAT([&] { netcdf_dimension(ours); }, ThrowsMessage<IoError>(StartsWith(ours + ": ")));

  // Classic: the library would read the missing records as zeros; the header's offsets tell.
  for (const int format : {0, NC_64BIT_OFFSET, NC_64BIT_DATA}) {
    SCOPED_TRACE(::testing::Message() << "format " << format);
    const std::string classic = dir.file("classic" + std::to_string(format) + ".nc");
    {
      CFile f(classic, format);
      const int dt = f.dim("time", NC_UNLIMITED), dy = f.dim("y", 20), dx = f.dim("x", 30);
      const int y = f.var("y", NC_DOUBLE, {dy}), x = f.var("x", NC_DOUBLE, {dx});
      const int u = f.var("u", NC_DOUBLE, {dt, dy, dx}), v = f.var("v", NC_FLOAT, {dt, dy, dx});
      f.text(u, "units", "m/s");
      f.end();
      std::vector<double> ys(20), xs(30);
      for (std::size_t i = 0; i < ys.size(); ++i) ys[i] = double(i);
      for (std::size_t i = 0; i < xs.size(); ++i) xs[i] = double(i);
      f.put(y, ys);
      f.put(x, xs);
      const std::vector<double> record(600, 1.5);
      for (std::size_t k = 0; k < 3; ++k)
        for (int c : {u, v}) f.put(c, {k, 0, 0}, {1, 20, 30}, record);
      f.close();
    }
    ASSERT_EQ(read_netcdf<2>(classic).size(), 3u);  // complete: accepted
    truncate_to_half(classic);
    EXPECT_THAT([&] { read_netcdf<2>(classic); },
                ThrowsMessage<IoError>(AllOf(StartsWith(classic + ": truncated file"), HasSubstr("variable 'v'"))));
  }
}
