#pragma once
// Typed exceptions. Every message a user can trigger names the file or element at fault.
#include <stdexcept>
#include <string>

namespace gcmap {

/// Base of all gcmap errors.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// Input data that violates a documented precondition (NaN coordinates, index out of range, ...).
struct InvalidInputError : Error {
  using Error::Error;
};
/// The mesh or label layout has the wrong topology (non-manifold, not a disk, ...).
struct TopologyError : Error {
  using Error::Error;
};
/// A linear solve failed.
struct SolverError : Error {
  using Error::Error;
};
/// Reading or writing a file failed: missing, truncated, malformed, unknown format.
struct IoError : Error {
  using Error::Error;
};

}  // namespace gcmap
