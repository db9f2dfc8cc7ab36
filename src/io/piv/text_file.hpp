#pragma once
// Private to partrans_io: a text file held as lines with their numbers, the field splitting
// and locale-independent number parsing the PIV readers share, and their error messages
// ("FILE:LINE: what was expected").
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace partrans::io::piv {

/// The whole file, split into lines (without "\n" or "\r\n"; a UTF-8 byte order mark at the
/// start dropped). Line numbers are 1-based, as an editor shows them.
class TextFile {
public:
  /// Reads `path`; IoError "PATH: cannot open file (...)" when it cannot, and
  /// "PATH:1: empty file; expected ..." when it holds nothing but white space.
  explicit TextFile(std::string path);
  /// Only the first `max_bytes` bytes of `path` (a line cut there is dropped unless it is the
  /// file's last), for telling the format from its first lines.
  TextFile(std::string path, std::size_t max_bytes);

  const std::string& path() const { return path_; }
  std::size_t line_count() const { return lines_.size(); }
  /// Line `number` (1-based, <= line_count()).
  std::string_view line(std::size_t number) const { return lines_[number - 1]; }
  /// The first line at or after `from` that is not blank; line_count() + 1 when there is none.
  std::size_t next_nonblank(std::size_t from) const;

  /// Throws IoError "PATH:LINE: what".
  [[noreturn]] void fail(std::size_t line, const std::string& what) const;

private:
  std::string path_;
  std::string text_;
  std::vector<std::string_view> lines_;
};

/// How the fields of a row are separated.
enum class Separator {
  whitespace,           ///< runs of spaces and tabs
  comma_or_whitespace,  ///< Tecplot: commas and/or white space between fields
  comma,                ///< one comma between fields (fields trimmed, may be empty)
  semicolon,            ///< one semicolon between fields
  tab,                  ///< one tab between fields (fields trimmed of spaces)
};

/// The fields of `line` (views into it).
std::vector<std::string_view> split_fields(std::string_view line, Separator separator);

/// The separator a header line uses: comma if it has one, else semicolon, else tab, else
/// white space.
Separator separator_of_header(std::string_view header);

/// `text` without leading and trailing spaces, tabs and carriage returns.
std::string_view trim(std::string_view text);
/// ASCII lower case.
std::string lower(std::string_view text);
bool blank(std::string_view text);

/// The number in `field` (trimmed; a leading '+' allowed; "nan", "inf" in any case), parsed
/// with std::from_chars (no locale); with `decimal_comma` a ',' is read as the decimal point.
/// nullopt when the field is not entirely one number.
std::optional<double> parse_number(std::string_view field, bool decimal_comma = false);

/// Whether every field of the line is a number (and there is at least one).
bool all_numbers(const std::vector<std::string_view>& fields, bool decimal_comma = false);

/// A column name as a header gives it: "x [mm]", "u (m/s)", "\"Vector type [-]\"".
struct ColumnName {
  std::string name;  ///< lower case, quotes and unit removed, trimmed: "x", "vector type"
  std::string unit;  ///< as written inside the brackets, trimmed; empty when none
};
ColumnName parse_column_name(std::string_view text);

/// The column names of a header line: split at `separator`; for white space, words are grouped
/// into one name up to a word that closes a bracket ("Vector type [-]", "x [px]") when the line
/// has brackets.
std::vector<ColumnName> parse_header(std::string_view line, Separator separator);

/// Comma-separated names for messages: "x, y, u, v".
std::string join(const std::vector<std::string>& names);

}  // namespace partrans::io::piv
