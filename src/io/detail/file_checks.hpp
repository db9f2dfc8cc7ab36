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

/// Throws IoError "PATH: WHAT needs about N GiB, more than the M GiB of memory of this
/// machine; ..." when `values` doubles, held twice (the library's copy and ours), would not fit
/// in the machine's physical memory: a header that claims a grid larger than any that could be
/// read fails before anything is allocated. `values` is a double so that no product of
/// extents overflows.
void require_memory_for(const std::string& path, double values, const std::string& what);

}  // namespace partrans::io::detail
