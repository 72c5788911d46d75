/// \file params_binding.hpp
/// Python side of a parameter struct's field table (runsim/common/field_info.hpp): one call adds
/// `Struct.fields()` (the table as a list of dicts) and `validate()` to its py::class_.
///
///   py::class_<MyParams> cls(m, "MyParams", "...");
///   cls.def(py::init<>()) ... ;          // attributes as usual
///   bind_field_table<MyParams>(cls);     // fields(), validate()
///
/// Each dict: name (C++ member), key (config key), type ('float', 'int', 'bool', 'enum',
/// 'vector'), size, unit, default (of a default-constructed struct: float, int, bool, the choice
/// name for an enum, a tuple of floats for a vector), min / max (inclusive) and gt / lt
/// (exclusive) bounds or None, choices (tuple of names, enums only) and doc.
#pragma once

#include <pybind11/pybind11.h>

#include <cmath>

#include "runsim/common/field_info.hpp"

namespace runsim::bindings {

namespace detail {

inline pybind11::object bound(double v, bool integral) {
  namespace py = pybind11;
  if (!std::isfinite(v)) return py::none();
  if (integral) return py::int_(static_cast<long long>(v));
  return py::float_(v);
}

template <class S>
pybind11::object field_value(const FieldInfo<S>& f, const double* v) {
  namespace py = pybind11;
  switch (f.type) {
    case FieldType::kReal: return py::float_(v[0]);
    case FieldType::kInt: return py::int_(static_cast<long long>(v[0]));
    case FieldType::kBool: return py::bool_(v[0] != 0.0);
    case FieldType::kEnum: return py::str(f.choices.at(static_cast<std::size_t>(v[0])));
    case FieldType::kVector: {
      py::tuple t(f.size);
      for (int i = 0; i < f.size; ++i) t[static_cast<std::size_t>(i)] = py::float_(v[i]);
      return std::move(t);
    }
  }
  return py::none();
}

}  // namespace detail

/// The field table of S as a list of dicts (see the file comment).
template <class S>
pybind11::list field_table(const S& defaults = S()) {
  namespace py = pybind11;
  py::list out;
  double v[kMaxFieldSize];
  for (const FieldInfo<S>& f : S::fields()) {
    f.get(defaults, v);
    py::dict d;
    d["name"] = f.name;
    d["key"] = f.key;
    d["type"] = to_string(f.type);
    d["size"] = f.size;
    d["unit"] = f.unit;
    d["default"] = detail::field_value(f, v);
    const bool ranged = f.type == FieldType::kReal || f.type == FieldType::kInt || f.type == FieldType::kVector;
    const bool integral = f.type == FieldType::kInt;
    // an int's implicit limits are its type's range, not a declared bound
    const bool lo_declared = ranged && !(integral && f.lo <= static_cast<double>(std::numeric_limits<int>::min()));
    const bool hi_declared = ranged && !(integral && f.hi >= static_cast<double>(std::numeric_limits<int>::max()));
    d["min"] = (lo_declared && !f.lo_open) ? detail::bound(f.lo, integral) : py::none();
    d["gt"] = (lo_declared && f.lo_open) ? detail::bound(f.lo, integral) : py::none();
    d["max"] = (hi_declared && !f.hi_open) ? detail::bound(f.hi, integral) : py::none();
    d["lt"] = (hi_declared && f.hi_open) ? detail::bound(f.hi, integral) : py::none();
    if (f.type == FieldType::kEnum) {
      py::tuple c(f.choices.size());
      for (std::size_t i = 0; i < f.choices.size(); ++i) c[i] = f.choices[i];
      d["choices"] = c;
    } else {
      d["choices"] = py::none();
    }
    d["doc"] = f.doc;
    out.append(d);
  }
  return out;
}

/// Add fields() and validate() to the class of S.
template <class S, class... Options>
void bind_field_table(pybind11::class_<S, Options...>& cls) {
  cls.def_static(
      "fields", []() { return field_table<S>(); },
      "The parameter table: one dict per field (name, key, type, size, unit, default, min, max, gt, "
      "lt, choices, doc); the defaults are those of a default-constructed struct.");
  cls.def("validate", &S::validate, "Raise ValueError naming the first bad field.");
}

}  // namespace runsim::bindings
