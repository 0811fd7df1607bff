#include "python/src/convert.hpp"

#include <cmath>
#include <sstream>

#include "core/errors.hpp"

namespace pkmlab::python {

Vec3 vec3(const py::handle& v, const char* what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1 || a.shape(0) != 3)
    throw Error(std::string(what) + ": expected three numbers");
  const Vec3 out(a.at(0), a.at(1), a.at(2));
  if (!out.allFinite()) throw Error(std::string(what) + ": not a finite point");
  return out;
}

py::array_t<double> array(const double* col_major, py::ssize_t rows, py::ssize_t cols) {
  py::array_t<double> out({rows, cols});
  auto o = out.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < rows; ++r)
    for (py::ssize_t c = 0; c < cols; ++c) o(r, c) = col_major[c * rows + r];
  return out;
}

py::array_t<double> vector_array(const double* v, py::ssize_t n) {
  py::array_t<double> out(n);
  auto o = out.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) o(i) = v[i];
  return out;
}

namespace {

toml::table table_of(const py::dict& d, const std::string& where);

// A Python value appended to `arr` as a TOML value of its concrete type, for the strict reader
// (which then checks types and ranges). Not a template over the inserter: a recursive template
// whose lambdas differ at each level would never stop instantiating.
void append(toml::array& arr, const py::handle& v, const std::string& where) {
  if (py::isinstance<py::bool_>(v)) {
    arr.push_back(v.cast<bool>());
  } else if (py::isinstance<py::int_>(v)) {
    arr.push_back(v.cast<std::int64_t>());
  } else if (py::isinstance<py::float_>(v)) {
    arr.push_back(v.cast<double>());
  } else if (py::isinstance<py::str>(v)) {
    arr.push_back(v.cast<std::string>());
  } else if (py::isinstance<py::dict>(v)) {
    arr.push_back(table_of(v.cast<py::dict>(), where));
  } else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    toml::array sub;
    for (const py::handle& e : v) append(sub, e, where);
    arr.push_back(std::move(sub));
  } else if (py::hasattr(v, "__index__")) {  // NumPy integers
    arr.push_back(v.cast<std::int64_t>());
  } else if (py::hasattr(v, "__float__")) {  // NumPy floats
    arr.push_back(v.cast<double>());
  } else {
    throw Error("configuration dict: field '" + where + "' = " + py::repr(v).cast<std::string>() +
                ": not a TOML value (a dict, list, str, bool, int or float)");
  }
}

toml::table table_of(const py::dict& d, const std::string& where) {
  toml::table t;
  for (const auto& [k, v] : d) {
    if (!py::isinstance<py::str>(k))
      throw Error("configuration dict" + (where.empty() ? "" : " '" + where + "'") + ": the key " +
                  py::repr(k).cast<std::string>() + " is not a string");
    const std::string key = k.cast<std::string>();
    toml::array one;
    append(one, v, where.empty() ? key : where + "." + key);
    one.get(0)->visit([&](auto& node) { t.insert_or_assign(key, std::move(node)); });
  }
  return t;
}

}  // namespace

ConfigSource config_source(const py::handle& config) {
  ConfigSource c;
  if (py::isinstance<py::dict>(config)) {
    std::ostringstream os;
    os << toml::toml_formatter(table_of(config.cast<py::dict>(), ""));
    c.text = os.str();
    return c;
  }
  const py::object fspath = py::module_::import("os").attr("fspath");
  try {
    c.path = fspath(config).cast<std::string>();
  } catch (const py::error_already_set&) {
    throw Error("configuration: expected a file path (str, os.PathLike) or a dict, got " +
                py::repr(config).cast<std::string>());
  }
  if (c.path.empty()) throw Error("configuration: an empty file path");
  return c;
}

TomlTable load(const ConfigSource& c) {
  return c.is_file() ? TomlTable::load(c.path) : TomlTable::parse(c.text, c.name());
}

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& e : j) l.append(to_python(e));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
      return d;
    }
    default:
      throw Error("result JSON: a value of an unexpected type");
  }
}

}  // namespace pkmlab::python
