#include "detail/vtk_xml_header.hpp"

#include <string_view>

#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLReader.h>

namespace partrans::io::detail {

namespace {

vtkXMLDataElement* first_piece(vtkXMLReader* reader, const char* kind) {
  vtkXMLDataElement* data = xml_data_set_element(reader, kind);
  return data ? data->FindNestedElementWithName("Piece") : nullptr;
}

}  // namespace

vtkXMLDataElement* xml_data_set_element(vtkXMLReader* reader, const char* kind) {
  vtkXMLDataParser* parser = reader ? reader->GetXMLParser() : nullptr;
  vtkXMLDataElement* root = parser ? parser->GetRootElement() : nullptr;
  return root ? root->FindNestedElementWithName(kind) : nullptr;
}

std::vector<ArrayInfo> xml_point_arrays(vtkXMLReader* reader, const char* kind) {
  std::vector<ArrayInfo> out;
  vtkXMLDataElement* piece = first_piece(reader, kind);
  vtkXMLDataElement* point_data = piece ? piece->FindNestedElementWithName("PointData") : nullptr;
  for (int i = 0; point_data && i < point_data->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* e = point_data->GetNestedElement(i);
    if (!e->GetName() || std::string_view(e->GetName()) != "DataArray") continue;
    const char* name = e->GetAttribute("Name");
    int components = 1;
    e->GetScalarAttribute("NumberOfComponents", components);
    out.push_back({name ? name : "", components});
  }
  return out;
}

XmlPieceSize xml_piece_size(vtkXMLReader* reader, const char* kind) {
  XmlPieceSize size;
  if (vtkXMLDataElement* piece = first_piece(reader, kind)) {
    piece->GetScalarAttribute("NumberOfPoints", size.points);
    piece->GetScalarAttribute("NumberOfCells", size.cells);
  }
  return size;
}

}  // namespace partrans::io::detail
