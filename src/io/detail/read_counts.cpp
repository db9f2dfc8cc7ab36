#include "detail/read_counts.hpp"

#include "partrans/io/format_registry.hpp"

namespace partrans::io::detail {

namespace {
thread_local ReadCounts counts;
}  // namespace

void count_read(ReadKind kind) {
  switch (kind) {
    case ReadKind::header: ++counts.headers; break;
    case ReadKind::geometry: ++counts.geometry; break;
    case ReadKind::data: ++counts.data; break;
  }
}

ReadCounts read_counts() { return counts; }

}  // namespace partrans::io::detail
