// The Python module's bridge to the `isd` subcommands and its exceptions.
#pragma once

#include "isd/support/interrupt.h"

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace isd::python {

/// isd.Error (a failure while running, the CLI's exit 1) and isd.InputError (bad input or usage, the
/// CLI's exit 2; a subclass of isd.Error and of ValueError). Their text is the CLI's message without
/// the "isd: error: " prefix; network-file errors keep their FILE:LINE:COL.
void register_exceptions(pybind11::module_& m);

/// A failure while running (isd.Error) and bad input (isd.InputError), thrown from C++.
struct RunError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Runs `isd ARGS… --json` in this process with the GIL released and returns its JSON result as a
/// Python object. What the subcommand writes to stderr (notes, warnings) is passed on to
/// sys.stderr; a non-zero exit raises with the subcommand's own error message.
pybind11::object run_cli_json(const std::vector<std::string>& args);

/// kwargs → command-line options: `name_x=v` → `--name-x v`, True → the flag, False/None → nothing,
/// a list or tuple → the option once per item, a dict → `--opt K=V` per item.
std::vector<std::string> kwargs_to_options(const pybind11::kwargs& kw);

/// A JSON value as the Python object it reads as (null → None).
pybind11::object to_python(const nlohmann::ordered_json& j);

/// Raises KeyboardInterrupt (py::error_already_set) when a SIGINT came while `sigint` was alive.
void raise_if_interrupted(const support::SigintToStop& sigint);

/// Runs `f` with the GIL released and SIGINT bridged to isd's stop flag (support::SigintToStop):
/// the long loops poll it, so Ctrl-C ends the call within a second and raises KeyboardInterrupt.
template <class F>
auto long_call(F&& f) {
  support::SigintToStop sigint;
  using R = decltype(f());
  if constexpr (std::is_void_v<R>) {
    {
      pybind11::gil_scoped_release release;
      f();
    }
    raise_if_interrupted(sigint);
  } else {
    std::optional<R> out;
    {
      pybind11::gil_scoped_release release;
      out.emplace(f());
    }
    raise_if_interrupted(sigint);
    return std::move(*out);
  }
}

/// A Python number as a double; anything else (a list, None, text) is an InputError naming `what`.
double number_arg(const pybind11::handle& v, const std::string& what);

/// The shortest text of `v` that reads back as the same double.
std::string exact_text(double v);

}  // namespace isd::python
