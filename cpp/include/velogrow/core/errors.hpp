#pragma once
// Exception classes of the velogrow core. Every error a user can cause derives
// from one of these, so the bindings can map them to Python exceptions.
#include <stdexcept>
#include <string>

namespace velogrow {

/// A parameter, array or mesh given by the caller is unusable (wrong shape,
/// NaN, negative radius, empty mesh). Maps to Python ValueError.
class InvalidInput : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

/// A wrong element type (dtype) was given. Maps to Python TypeError.
class InvalidType : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

/// A file is truncated, corrupted or not a velogrow file. Maps to a
/// ValueError subclass.
class FormatError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// A file could not be opened, read or written. Maps to OSError.
class IoError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// A surface invariant does not hold (reported by check()). Maps to a
/// RuntimeError subclass.
class InvariantError : public std::logic_error {
public:
  using std::logic_error::logic_error;
};

} // namespace velogrow
