#pragma once
// Errors Handsight reports to the user. Every error names the thing (file, source, key)
// and the reason; the CLI prints what() and exits non-zero, it never aborts.
#include <stdexcept>
#include <string>

namespace handsight {

/// Base of every error Handsight throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad user input: a missing or corrupt file, a malformed config, a bad argument.
class InputError : public Error {
 public:
  using Error::Error;
};

/// A source that cannot be opened, or that fails while running (camera vanished).
class SourceError : public Error {
 public:
  using Error::Error;
};

/// A sink that cannot be opened or written (port in use, disk full).
class SinkError : public Error {
 public:
  using Error::Error;
};

/// An operation the user cancelled before it finished (a calibration run): nothing was written.
class Cancelled : public Error {
 public:
  using Error::Error;
};

}  // namespace handsight
