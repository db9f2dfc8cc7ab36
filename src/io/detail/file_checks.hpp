#pragma once
// Checks on input files shared by the VTK readers.
#include <string>

namespace partrans::io::detail {

/// Throws IoError "PATH: cannot open file (...)" when `path` is a folder or cannot be read.
void require_readable(const std::string& path);

/// Whether the file ends with the closing tag of the VTKFile element (trailing white space
/// allowed), as every XML file VTK writes does. VTK 9.1 does not notice all truncations by
/// itself: a RectilinearGrid cut inside its coordinate arrays reads back with uninitialised
/// coordinates and no error.
bool ends_with_closing_tag(const std::string& path);

}  // namespace partrans::io::detail
