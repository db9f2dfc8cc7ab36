// The single entry point for velocity files (velocity_reader.hpp): formats resolved from
// extensions and contents, the dimension detected, explicit formats and their errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "partrans/core/error.hpp"
#include "partrans/io/netcdf_reader.hpp"
#include "partrans/io/velocity_reader.hpp"
#include "partrans/io/vtk_writer.hpp"
#include "temp_folder.hpp"

using namespace partrans;
using namespace partrans::io;
using ::testing::HasSubstr;

namespace {
const std::string kPiv = std::string(PARTRANS_SOURCE_DIR) + "/tests/data/piv/";
}

TEST(VelocityReader, ResolvesFormatsFromExtensionsAndContents) {
  const ReadOptions o;
  EXPECT_EQ(resolve_format(kPiv + "insight_soapfilm.vec", o), "tsi");
  EXPECT_EQ(resolve_format(kPiv + "davis_B00001.txt", o), "davis");
  EXPECT_EQ(resolve_format(kPiv + "openpiv_exp1_001_b.txt", o), "openpiv");
  EXPECT_EQ(resolve_format("a.vti", o), "vti");
  EXPECT_EQ(resolve_format("a.VTU", o), "vtu");
  EXPECT_EQ(resolve_format("flow.nc", o), "netcdf");
  EXPECT_EQ(resolve_format("case/case.foam", o), "openfoam");
  ReadOptions csv;
  csv.format = "csv";
  EXPECT_EQ(resolve_format("anything.dat", csv), "csv");
}

TEST(VelocityReader, UnknownFormatsListTheKnownOnes) {
  ReadOptions o;
  o.format = "tecplot";
  try {
    resolve_format("field.dat", o);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("field.dat: unknown format 'tecplot'; known formats: vti, vtr, vts, vtk, vtu, "
                                    "openfoam, netcdf, tsi, davis, openpiv, pivlab, csv, or auto"));
  }
  EXPECT_THROW(resolve_format("/nonexistent/field.txt", ReadOptions{}), IoError);
}

TEST(VelocityReader, DetectsTheDimensionAndReadsEveryKind) {
  const partrans::io::testing::TempFolder dir;
  // A 3D grid written as .vtr and as NetCDF, read back through the one entry point.
  std::array<Axis, 3> axes = {Axis::from_nodes({0, 0.1, 0.3}), Axis::uniform(0, 1, 3), Axis::uniform(0, 2, 4)};
  const Grid<3> grid(axes);
  std::vector<double> u(grid.node_count() * 3);
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = 0.01 * double(k);
  const auto vtr = (dir.path() / "u.vtr").string();
  write_grid<3>(vtr, grid, {{"U", &u, 3}});
  EXPECT_EQ(velocity_file_dimension(vtr, ReadOptions{}), 3);
  const auto from_vtr = read_velocity_file<3>(vtr, ReadOptions{});
  ASSERT_EQ(from_vtr.size(), 1u);
  EXPECT_EQ(from_vtr[0].values, u);

  VectorFieldData<3> d;
  d.grid = grid;
  d.values = u;
  d.valid.assign(grid.node_count(), 1);
  d.length_unit = "m";
  d.velocity_unit = "m/s";
  const auto nc = (dir.path() / "u.nc").string();
  write_netcdf<3>(nc, {d});
  EXPECT_EQ(velocity_file_dimension(nc, ReadOptions{}), 3);
  const auto from_nc = read_velocity_file<3>(nc, ReadOptions{});
  ASSERT_EQ(from_nc.size(), 1u);
  EXPECT_EQ(from_nc[0].values, u);
  EXPECT_EQ(from_nc[0].velocity_unit, "m/s");

  // PIV exports are planes, and a plane cannot be read as 3D.
  EXPECT_EQ(velocity_file_dimension(kPiv + "davis_B00001.txt", ReadOptions{}), 2);
  EXPECT_EQ(read_velocity_file<2>(kPiv + "davis_B00001.txt", ReadOptions{}).at(0).grid.node_count(), 64u * 64u);
  EXPECT_THROW(read_velocity_file<3>(kPiv + "davis_B00001.txt", ReadOptions{}), IoError);
}
