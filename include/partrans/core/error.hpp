#pragma once
// Exceptions of partrans. Every message starts with where it came from (a file and key or
// line, or a function) and says what was expected. The command line maps InputError,
// ConfigError and IoError to exit status 2.
#include <stdexcept>
#include <string>

namespace partrans {

/// Base of all partrans errors.
class Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Bad data given to the library: non-finite velocities, particles outside a field.
class InputError : public Error {
public:
  using Error::Error;
};

/// A case file or option that is malformed, mistyped or inconsistent.
class ConfigError : public Error {
public:
  using Error::Error;
};

/// A file that cannot be read or written.
class IoError : public Error {
public:
  using Error::Error;
};

}  // namespace partrans

/// Always-on check of input: throws `type` with the message when `cond` is false.
#define PARTRANS_REQUIRE(cond, type, message) \
  do {                                        \
    if (!(cond)) throw type(message);         \
  } while (false)

/// Debug-only check of an internal invariant (compiled out with NDEBUG).
#ifdef NDEBUG
#define PARTRANS_ASSERT(cond) ((void)0)
#else
#include <cassert>
#define PARTRANS_ASSERT(cond) assert(cond)
#endif
