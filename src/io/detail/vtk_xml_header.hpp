#pragma once
// Private to partrans_io: what a VTK XML reader's parsed header says before any data is read
// (after UpdateInformation, the reader keeps the element tree of the file's XML).
#include <string>
#include <vector>

#include "partrans/io/field_metadata.hpp"

class vtkXMLDataElement;
class vtkXMLReader;

namespace partrans::io::detail {

/// The element of the data set (`kind`: "ImageData", "StructuredGrid", ...) in the parsed
/// header of `reader`, or null when the reader has not parsed one.
vtkXMLDataElement* xml_data_set_element(vtkXMLReader* reader, const char* kind);

/// The point arrays the first Piece of the data set declares: names and NumberOfComponents
/// (1 when the attribute is absent, as VTK reads it), in the file's order. Empty when the
/// header has none or was not parsed.
std::vector<ArrayInfo> xml_point_arrays(vtkXMLReader* reader, const char* kind);

/// The number of points and cells the first Piece declares (0 when it does not say).
struct XmlPieceSize {
  long long points = 0;
  long long cells = 0;
};
XmlPieceSize xml_piece_size(vtkXMLReader* reader, const char* kind);

}  // namespace partrans::io::detail
