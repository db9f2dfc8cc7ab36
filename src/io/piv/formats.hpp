#pragma once
// Private to partrans_io: one reader per PIV export format, from the file's lines to its rows
// and units (piv_reader.hpp describes the formats). Each throws IoError "FILE:LINE: ".
#include "piv/point_grid.hpp"
#include "piv/text_file.hpp"

namespace partrans::io::piv {

PointTable read_tsi_vec(const TextFile& file);
PointTable read_davis_txt(const TextFile& file, bool zero_is_invalid);
PointTable read_openpiv_txt(const TextFile& file);
PointTable read_pivlab_txt(const TextFile& file);
PointTable read_csv_table(const TextFile& file);

}  // namespace partrans::io::piv
