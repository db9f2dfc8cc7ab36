#pragma once
// Reading 2D PIV vector fields from the text exports of common PIV packages.
//
// Every format lists one vector per row, at scattered (x, y) points that must form a tensor
// grid: the distinct x and the distinct y (equal within 1e-6 of the largest gap between
// distinct values) span nx * ny nodes, nx, ny >= 2, and every node occurs exactly once. Rows
// may come in any order (x or y fastest, y decreasing as DaVis and TSI write it): each row is
// mapped to its node, and the axes increase. An axis whose nodes all lie within 1e-3 of its
// mean spacing from equally spaced ones is uniform (Axis::uniform from the first to the last
// node: the exports print about 6 significant digits, DaVis's coordinates deviate by 1.5e-4 of
// the spacing); any other increasing nodes give a rectilinear axis (Axis::from_nodes). Blank
// lines and lines starting with '#' among the rows are skipped.
//
// Formats and their columns ("format" is the name read_piv takes):
//   tsi      TSI Insight .vec: a Tecplot header (TITLE=, VARIABLES="X mm", "Y mm", "U m/s",
//            "V m/s", "CHC", ..., ZONE I=.., J=.., F=POINT, possibly over several lines), then
//            I*J comma-separated rows. Units from the VARIABLES names ("pixel" reads as px and,
//            for U and V, px/frame). CHC, TSI's per-vector status code, follows TSI's convention:
//            CHC > 0 is a valid vector, CHC <= 0 an invalid one (`flagged`): the zero vectors
//            Insight leaves at the edges and in holes carry -1 or -3, and so do vectors it
//            rejected but kept the values of. Without a CHC column every finite vector is valid.
//            A row count other than I*J is an error; rows may run x or y fastest.
//   davis    LaVision DaVis text export: `#DaVis 8.1.6 2D-vector 32 64 64 "position" "mm"
//            "position" "mm" "velocity" "m/s"` (the last two numbers are nx and ny; then the
//            x, y and velocity quantities with their units), tab-separated x y u v rows with a
//            comma (or a point) as decimal separator. DaVis has no status column and writes
//            masked and rejected vectors as exactly (0, 0): those are read as invalid
//            (`flagged`) unless PivReadOptions::davis_zero_is_invalid is false.
//   openpiv  OpenPIV text (tools.save): whitespace-separated columns. With a '#' header line
//            naming them (OpenPIV writes "# x y u v flags mask"), by name: x, y, u, v; flags
//            (0 valid, 1 outlier, 2 interpolated: any nonzero is invalid, as OpenPIV's own
//            display treats it); mask (nonzero: masked, invalid); others (s2n, ...) ignored.
//            Without a header: 4 columns x y u v, 5 columns x y u v s2n (signal-to-noise,
//            ignored: no threshold is applied), 6 columns x y u v flags mask. Positions in
//            pixels and velocities in pixels per frame (px, px/frame) unless header names give
//            units in brackets.
//   pivlab   PIVlab ASCII export: optional lines "PIVlab ..., ASCII chart output ..." and
//            "FRAME: ...", then a header "x [m],y [m],u [m/s],v [m/s],Vector type [-],
//            vorticity [1/s],..." (or in px and px/frame), delimited by commas, tabs or spaces.
//            Units from the brackets. NaN values are invalid (`non_finite`); "Vector type" 0
//            (masked) is invalid (`flagged`), 1 (valid) and 2 (interpolated) are kept.
//   csv      a header naming the columns, then rows, separated by commas (or semicolons or
//            tabs, whichever the header uses; with those a comma in a number is its decimal
//            separator). Required x, y, u, v (case-insensitive); z and w are ignored for a 2D
//            field; optional status columns: `valid` (0 invalid), `mask` (nonzero: masked,
//            invalid), `flag`/`flags` (nonzero invalid). Units in brackets or parentheses:
//            "x [mm]", "u (m/s)". An empty u or v field is a missing vector (`non_finite`).
//   In every format a NaN or infinite u or v is invalid (`non_finite`); a status, mask or flag
//   column marking a row invalid counts it `flagged` (the status is looked at first, so each
//   invalid node is counted once). Invalid nodes hold NaN and valid[node] = 0: no vector
//   silently becomes zero. A NaN status is invalid. The x and y units must agree, and the u
//   and v units.
//
// Every failure is an IoError whose message starts with "FILE:LINE: " (the line in the file,
// 1-based) and says what was expected: an empty file, a header that is not the format's, a
// row with the wrong number of columns (both counts), a field that is not a number (the
// column), fewer or more rows than the header announces ("truncated?"), points that are not a
// tensor grid ("scattered points: not a structured grid", naming the first offending row) or
// occur twice ("duplicate point", with the line of the first occurrence). An unknown format
// name is an IoError "FILE: unknown PIV format ..." listing the known ones. Numbers are parsed
// with std::from_chars, independent of the locale (a leading '+', "NaN" and "inf" allowed).
// Each call reads the file anew and keeps no state: the functions are thread safe.
#include <optional>
#include <string>
#include <vector>

#include "partrans/io/field_data.hpp"
#include "partrans/io/field_metadata.hpp"

namespace partrans::io {

struct PivReadOptions {
  /// DaVis text exports write masked and rejected vectors as exactly (0, 0) and have no status
  /// column: true reads them as invalid (counted in `flagged`), false as measured zeros.
  bool davis_zero_is_invalid = true;
};

/// The format names read_piv accepts besides "auto": "tsi", "davis", "openpiv", "pivlab", "csv".
const std::vector<std::string>& piv_formats();

/// The format of a PIV export, from its first lines and its extension: `#DaVis` -> "davis";
/// `TITLE=` or `VARIABLES=` -> "tsi"; `PIVlab` or a header with PIVlab's own columns (Vector
/// type, vorticity, magnitude, ...) -> "pivlab"; a '#' line naming x y u v without commas, or
/// rows of numbers separated by white space -> "openpiv"; another header naming x, y, u, v ->
/// "csv"; otherwise a ".vec" extension -> "tsi". Throws IoError ("FILE:LINE: ") when the file
/// cannot be read, is empty or matches none of them (listing the known formats).
std::string detect_piv_format(const std::string& path);

/// detect_piv_format from the first 64 KiB of the file only, without throwing: nullopt when
/// the file cannot be read, is empty, or its first lines match none of the formats (a file
/// whose header lies beyond 64 KiB of comments is left to detect_piv_format).
std::optional<std::string> sniff_piv_format(const std::string& path);

/// What read_piv(path, format, options) returns, as FieldMetadata: the file is read and its
/// points put on their grid (the exports are small, and only the rows tell the grid of most
/// formats). format: the PIV format name; one snapshot without time; arrays {"velocity", 2}.
FieldMetadata probe_piv(const std::string& path, const std::string& format = "auto",
                        const PivReadOptions& options = {});

/// Reads a PIV export of the format detect_piv_format finds.
VectorFieldData<2> read_piv(const std::string& path, const PivReadOptions& options = {});

/// Reads a PIV export of the given format: one of piv_formats(), or "auto" to detect it.
/// Throws IoError for an unknown format name, listing the known ones.
VectorFieldData<2> read_piv(const std::string& path, const std::string& format, const PivReadOptions& options = {});

}  // namespace partrans::io
