// Errors of configuration and loading. The per-sample path never throws: it returns a Status.
#pragma once

#include <stdexcept>
#include <string>

namespace proprio {

/// A problem with input the user controls (a file, an option, a model), with the offending
/// location and value in the message. The CLI prints what() and exits non-zero.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace proprio
