#pragma once
// OpenFOAM cases written by hand for the tests: a blockMesh-like box of hexahedra with its
// patches, system/controlDict, and velocity or scalar fields per time folder.
#include <array>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace partrans::io::testing {

namespace foam_detail {
namespace fs = std::filesystem;
using Point = std::array<double, 3>;
using Field = std::function<Point(const Point&)>;

inline void foam_header(std::ostream& o, const std::string& cls, const std::string& location, const std::string& object) {
  o << "/*--------------------------------*- C++ -*----------------------------------*\\\n"
       "  =========                 |\n"
       "  \\\\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox\n"
       "   \\\\    /   O peration     |\n"
       "    \\\\  /    A nd           |\n"
       "     \\\\/     M anipulation  |\n"
       "\\*---------------------------------------------------------------------------*/\n"
       "FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       "
    << cls << ";\n    location    \"" << location << "\";\n    object      " << object
    << ";\n}\n// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n\n";
}

/// A blockMesh-like case: box [lo, hi] cut into n[0] x n[1] x n[2] hexahedra, patches `walls`
/// (the x and y faces) and `frontAndBack` (the z faces; type empty when `two_d`), and
/// system/controlDict. Faces as OpenFOAM orders them: internal faces first, by owner then
/// neighbour, normals from owner to neighbour (outwards on the boundary).
class FoamCase {
public:
  FoamCase(fs::path folder, std::array<int, 3> n, Point lo, Point hi, bool two_d)
      : folder_(std::move(folder)), n_(n), lo_(lo), hi_(hi), two_d_(two_d) {
    fs::create_directories(folder_ / "constant" / "polyMesh");
    fs::create_directories(folder_ / "system");
    write_mesh();
    std::ofstream o(folder_ / "system" / "controlDict");
    foam_header(o, "dictionary", "system", "controlDict");
    o << "application     icoFoam;\nstartFrom       startTime;\nstartTime       0;\nstopAt          endTime;\n"
         "endTime         1;\ndeltaT          0.005;\nwriteControl    timeStep;\nwriteInterval   100;\n"
         "purgeWrite      0;\nwriteFormat     ascii;\nwritePrecision  6;\nwriteCompression off;\n"
         "timeFormat      general;\ntimePrecision   6;\nrunTimeModifiable true;\n";
  }

  const fs::path& folder() const { return folder_; }
  std::size_t cells() const { return std::size_t(n_[0]) * std::size_t(n_[1]) * std::size_t(n_[2]); }
  Point centre(std::size_t c) const {
    const std::size_t i = c % std::size_t(n_[0]), j = (c / std::size_t(n_[0])) % std::size_t(n_[1]),
                      k = c / (std::size_t(n_[0]) * std::size_t(n_[1]));
    const std::array<std::size_t, 3> ijk{i, j, k};
    Point x;
    for (std::size_t a = 0; a < 3; ++a) x[a] = lo_[a] + (hi_[a] - lo_[a]) * (double(ijk[a]) + 0.5) / n_[a];
    return x;
  }

  /// time/U: uniform `u` or, with `per_cell`, u at each cell centre (nonuniform List<vector>).
  void write_velocity(const std::string& time, Point u, const Field& per_cell = nullptr,
                      const std::string& name = "U") const {
    fs::create_directories(folder_ / time);
    std::ofstream o(folder_ / time / name);
    o.precision(17);
    foam_header(o, "volVectorField", time, name);
    o << "dimensions      [0 1 -1 0 0 0 0];\n\n";
    if (per_cell) {
      o << "internalField   nonuniform List<vector> \n" << cells() << "\n(\n";
      for (std::size_t c = 0; c < cells(); ++c) {
        const Point v = per_cell(centre(c));
        o << "(" << v[0] << " " << v[1] << " " << v[2] << ")\n";
      }
      o << ")\n;\n\n";
    } else {
      o << "internalField   uniform (" << u[0] << " " << u[1] << " " << u[2] << ");\n\n";
    }
    o << "boundaryField\n{\n    walls\n    {\n        type            zeroGradient;\n    }\n"
         "    frontAndBack\n    {\n        type            "
      << (two_d_ ? "empty" : "zeroGradient") << ";\n    }\n}\n";
  }

  void write_scalar(const std::string& time, const std::string& name, double value) const {
    std::ofstream o(folder_ / time / name);
    foam_header(o, "volScalarField", time, name);
    o << "dimensions      [0 2 -2 0 0 0 0];\n\ninternalField   uniform " << value
      << ";\n\nboundaryField\n{\n    walls\n    {\n        type            zeroGradient;\n    }\n"
         "    frontAndBack\n    {\n        type            "
      << (two_d_ ? "empty" : "zeroGradient") << ";\n    }\n}\n";
  }

private:
  struct Face {
    std::array<int, 4> v;
    int owner, neighbour;
  };

  int point(int i, int j, int k) const { return i + (n_[0] + 1) * (j + (n_[1] + 1) * k); }
  int cell(int i, int j, int k) const { return i + n_[0] * (j + n_[1] * k); }

  void write_mesh() const {
    const auto [nx, ny, nz] = n_;
    {
      std::ofstream o(folder_ / "constant" / "polyMesh" / "points");
      o.precision(17);
      foam_header(o, "vectorField", "constant/polyMesh", "points");
      o << (nx + 1) * (ny + 1) * (nz + 1) << "\n(\n";
      for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
          for (int i = 0; i <= nx; ++i)
            o << "(" << lo_[0] + (hi_[0] - lo_[0]) * i / nx << " " << lo_[1] + (hi_[1] - lo_[1]) * j / ny << " "
              << lo_[2] + (hi_[2] - lo_[2]) * k / nz << ")\n";
      o << ")\n";
    }
    std::vector<Face> internal, walls, front_back;
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {  // neighbours in increasing order: +x, +y, +z
          if (i + 1 < nx)
            internal.push_back({{point(i + 1, j, k), point(i + 1, j + 1, k), point(i + 1, j + 1, k + 1),
                                 point(i + 1, j, k + 1)},
                                cell(i, j, k), cell(i + 1, j, k)});
          if (j + 1 < ny)
            internal.push_back({{point(i, j + 1, k), point(i, j + 1, k + 1), point(i + 1, j + 1, k + 1),
                                 point(i + 1, j + 1, k)},
                                cell(i, j, k), cell(i, j + 1, k)});
          if (k + 1 < nz)
            internal.push_back({{point(i, j, k + 1), point(i + 1, j, k + 1), point(i + 1, j + 1, k + 1),
                                 point(i, j + 1, k + 1)},
                                cell(i, j, k), cell(i, j, k + 1)});
        }
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        walls.push_back({{point(0, j, k), point(0, j, k + 1), point(0, j + 1, k + 1), point(0, j + 1, k)},
                         cell(0, j, k), -1});
        walls.push_back({{point(nx, j, k), point(nx, j + 1, k), point(nx, j + 1, k + 1), point(nx, j, k + 1)},
                         cell(nx - 1, j, k), -1});
      }
    for (int k = 0; k < nz; ++k)
      for (int i = 0; i < nx; ++i) {
        walls.push_back({{point(i, 0, k), point(i + 1, 0, k), point(i + 1, 0, k + 1), point(i, 0, k + 1)},
                         cell(i, 0, k), -1});
        walls.push_back({{point(i, ny, k), point(i, ny, k + 1), point(i + 1, ny, k + 1), point(i + 1, ny, k)},
                         cell(i, ny - 1, k), -1});
      }
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        front_back.push_back({{point(i, j, 0), point(i, j + 1, 0), point(i + 1, j + 1, 0), point(i + 1, j, 0)},
                              cell(i, j, 0), -1});
        front_back.push_back({{point(i, j, nz), point(i + 1, j, nz), point(i + 1, j + 1, nz), point(i, j + 1, nz)},
                              cell(i, j, nz - 1), -1});
      }
    std::vector<Face> all = internal;
    all.insert(all.end(), walls.begin(), walls.end());
    all.insert(all.end(), front_back.begin(), front_back.end());
    {
      std::ofstream o(folder_ / "constant" / "polyMesh" / "faces");
      foam_header(o, "faceList", "constant/polyMesh", "faces");
      o << all.size() << "\n(\n";
      for (const auto& f : all) o << "4(" << f.v[0] << " " << f.v[1] << " " << f.v[2] << " " << f.v[3] << ")\n";
      o << ")\n";
    }
    {
      std::ofstream o(folder_ / "constant" / "polyMesh" / "owner");
      foam_header(o, "labelList", "constant/polyMesh", "owner");
      o << all.size() << "\n(\n";
      for (const auto& f : all) o << f.owner << "\n";
      o << ")\n";
    }
    {
      std::ofstream o(folder_ / "constant" / "polyMesh" / "neighbour");
      foam_header(o, "labelList", "constant/polyMesh", "neighbour");
      o << internal.size() << "\n(\n";
      for (const auto& f : internal) o << f.neighbour << "\n";
      o << ")\n";
    }
    std::ofstream o(folder_ / "constant" / "polyMesh" / "boundary");
    foam_header(o, "polyBoundaryMesh", "constant/polyMesh", "boundary");
    o << "2\n(\n    walls\n    {\n        type            wall;\n        inGroups        List<word> 1(wall);\n"
         "        nFaces          "
      << walls.size() << ";\n        startFace       " << internal.size()
      << ";\n    }\n    frontAndBack\n    {\n        type            " << (two_d_ ? "empty" : "patch")
      << ";\n        inGroups        List<word> 1(" << (two_d_ ? "empty" : "patch")
      << ");\n        nFaces          " << front_back.size() << ";\n        startFace       "
      << internal.size() + walls.size() << ";\n    }\n)\n";
  }

  fs::path folder_;
  std::array<int, 3> n_;
  Point lo_, hi_;
  bool two_d_;
};

}  // namespace foam_detail

using foam_detail::FoamCase;

}  // namespace partrans::io::testing
