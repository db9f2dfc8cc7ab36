#pragma once
// Atomic creation of output files: content goes to a temporary name in the destination's
// folder, which is renamed onto the destination only once complete.
#include <functional>
#include <string>

namespace partrans::io {

/// Calls `write(temporary_path)`, then renames the temporary onto `path`. If `write` throws,
/// the temporary is removed and the exception propagates; `path` is untouched.
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

/// Writes `text` to `path` atomically. Throws IoError naming the file on failure.
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace partrans::io
