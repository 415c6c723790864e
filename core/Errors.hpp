// Exceptions thrown by the core and the engines. The Python module translates each
// into its own Python exception class (mesolith.ParameterError, mesolith.InstabilityError,
// mesolith.StateError), so a script sees a clear message and never a crash.
#pragma once
#include <stdexcept>
#include <string>

namespace mesolith {

// A parameter (engine parameter, body or bond attribute, scene setting) got a value outside
// its allowed range or of the wrong type, or a name that does not exist. The message names
// the parameter and the allowed range.
class ParameterError : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

// The integration went numerically wrong (NaN, energy blow-up, a non-converging iteration).
// The message says where (step, body or link) and what to change.
class InstabilityError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// The scene is not in a state where the requested operation makes sense (for example an
// engine list with no integrator asked to advance time, or an output file that cannot be
// written).
class StateError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

}  // namespace mesolith
