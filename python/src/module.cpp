// pkmlab._core: the Python module (python/pkmlab/__init__.py re-exports it). pkmlab's errors
// become Python exceptions with the program's messages:
//   pkmlab.Error (RuntimeError) <- ConfigError, ParameterError, KinematicsError
#include <pybind11/pybind11.h>

#include "core/errors.hpp"
#include "experiments/config/toml.hpp"
#include "experiments/io/files.hpp"
#include "python/src/bindings.hpp"

namespace py = pybind11;

namespace {

// The exception types live as long as the interpreter (never destroyed after it).
PyObject* g_error = nullptr;
PyObject* g_config_error = nullptr;
PyObject* g_parameter_error = nullptr;
PyObject* g_kinematics_error = nullptr;

PyObject* add_exception(py::module_& m, const char* name, PyObject* base, const char* doc) {
  const std::string qualified = std::string("pkmlab.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, base, nullptr);
  if (type == nullptr) throw py::error_already_set();
  Py_INCREF(type);
  if (PyModule_AddObject(m.ptr(), name, type) != 0) throw py::error_already_set();
  return type;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "pkmlab: dynamics and robust control of parallel kinematic machines";
  g_error = add_exception(m, "Error", PyExc_RuntimeError, "An error of pkmlab (its message).");
  g_config_error = add_exception(m, "ConfigError", g_error,
                                 "A configuration that cannot be used: file, line, field, reason.");
  g_parameter_error =
      add_exception(m, "ParameterError", g_error, "A parameter that does not describe a machine.");
  g_kinematics_error = add_exception(
      m, "KinematicsError", g_error,
      "An unreachable point, a singularity, a non-converged FK, a joint out of range.");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const pkmlab::ConfigError& e) {
      PyErr_SetString(g_config_error, e.what());
    } catch (const pkmlab::ParameterError& e) {
      PyErr_SetString(g_parameter_error, e.what());
    } catch (const pkmlab::KinematicsError& e) {
      PyErr_SetString(g_kinematics_error, e.what());
    } catch (const pkmlab::Error& e) {
      PyErr_SetString(g_error, e.what());
    }
  });
  m.attr("version") = pkmlab::pkmlab_version();
  pkmlab::python::bind_machines(m);
  pkmlab::python::bind_runs(m);
}
