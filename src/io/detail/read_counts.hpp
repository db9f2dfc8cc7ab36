#pragma once
// Private to partrans_io: the counters behind detail::read_counts() (format_registry.hpp).
// Each reader counts what it reads of a file: its header, its geometry without point data
// (points, cells, coordinates), or its point data. One count per pass over the file, not per
// array or snapshot.
namespace partrans::io::detail {

enum class ReadKind { header, geometry, data };

/// Adds one read of `kind` to this thread's counts.
void count_read(ReadKind kind);

}  // namespace partrans::io::detail
