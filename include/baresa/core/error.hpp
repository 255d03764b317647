#pragma once
// Error kinds of baresa. Every failure is an exception whose what() is one line (the CLI
// prints it as is); InputError is the user's fault (bad file, bad argument: exit code 2),
// DeviceError is the OpenCL runtime's (exit code 1).
#include <stdexcept>
#include <string>

namespace baresa {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Malformed or missing input: files, meshes, arguments.
class InputError : public Error {
 public:
  using Error::Error;
};

// Wrong command-line usage (unknown option, missing argument): exit code 2.
class UsageError : public InputError {
 public:
  using InputError::InputError;
};

// OpenCL failure. `details()` holds multi-line extra text such as a program build log.
class DeviceError : public Error {
 public:
  DeviceError(const std::string& message, std::string details = {})
      : Error(message), details_(std::move(details)) {}
  const std::string& details() const { return details_; }

 private:
  std::string details_;
};

}  // namespace baresa
