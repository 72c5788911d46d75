/// \file field_info.hpp
/// One declaration per parameter: a static field table of a parameter struct (name, member,
/// unit, range or choices, doc). The struct's own member initialisers are the defaults; the table
/// reads them from a default-constructed struct, so nothing is declared twice. The table drives
/// the struct's validate() (range and finiteness checks, one message naming the field), the
/// Python bindings (`Struct.fields()`) and the Python config dataclasses built from them.
///
/// Declaring a table (at set-up time; allocates):
///
///   const std::vector<FieldInfo<MyParams>>& MyParams::fields() {
///     static const auto table = [] {
///       FieldTable<MyParams> t;
///       RUNSIM_FIELD(t, mass_kg, "kg", "robot mass").gt(0.0);
///       RUNSIM_FIELD(t, n_preview, "", "preview phases").range(2, 10);
///       RUNSIM_FIELD(t, mode, "", "how targets are chosen").choices({"analytic", "optimal"});
///       return t.take();
///     }();
///     return table;
///   }
///
/// Supported member types: double, int, bool, enums (values 0..k-1, one choice name each) and
/// fixed-size Eigen vectors of doubles (every entry checked against the range).
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace runsim {

/// Kind of value a field holds.
enum class FieldType : int { kReal = 0, kInt = 1, kBool = 2, kEnum = 3, kVector = 4 };

inline const char* to_string(FieldType t) {
  switch (t) {
    case FieldType::kReal: return "float";
    case FieldType::kInt: return "int";
    case FieldType::kBool: return "bool";
    case FieldType::kEnum: return "enum";
    case FieldType::kVector: return "vector";
  }
  return "unknown";
}

/// Description of one member of parameter struct S. Values travel as doubles (ints, bools and
/// enum values are exact in a double).
template <class S>
struct FieldInfo {
  std::string name;          ///< the C++ member name
  std::string key;           ///< the config key (== name unless the table says otherwise)
  FieldType type = FieldType::kReal;
  int size = 1;              ///< number of values (vector length; 1 otherwise)
  std::string unit;          ///< SI unit ("" for dimensionless, counts, flags and choices)
  double lo = -std::numeric_limits<double>::infinity();  ///< lower bound (every entry)
  double hi = std::numeric_limits<double>::infinity();   ///< upper bound
  bool lo_open = false;      ///< lo exclusive (value > lo) instead of inclusive (>=)
  bool hi_open = false;      ///< hi exclusive
  std::vector<std::string> choices;  ///< kEnum: the name of value i
  std::string doc;
  std::function<void(const S&, double*)> get;  ///< writes size values
  std::function<void(S&, const double*)> set;  ///< reads size values

  // ---- builder helpers (chained after FieldTable::add) ----
  FieldInfo& min(double v) { lo = v; lo_open = false; return *this; }
  FieldInfo& gt(double v) { lo = v; lo_open = true; return *this; }
  FieldInfo& max(double v) { hi = v; hi_open = false; return *this; }
  FieldInfo& lt(double v) { hi = v; hi_open = true; return *this; }
  FieldInfo& range(double a, double b) { return min(a).max(b); }
  FieldInfo& choice_names(std::vector<std::string> names) {
    choices = std::move(names);
    lo = 0.0;
    hi = static_cast<double>(choices.size()) - 1.0;
    return *this;
  }
  FieldInfo& config_key(std::string k) { key = std::move(k); return *this; }

  /// Empty if v (size values) is admissible, else the reason ("must be > 0, got -1").
  std::string check(const double* v) const {
    for (int i = 0; i < size; ++i) {
      const double x = v[i];
      if (!std::isfinite(x)) return "must be finite, got " + format(x);
      if (type == FieldType::kEnum) {
        if (x != std::floor(x) || x < lo || x > hi) {
          std::string names;
          for (const auto& c : choices) names += (names.empty() ? "" : ", ") + c;
          return "must be one of " + names + ", got " + format(x);
        }
        continue;
      }
      if (lo_open ? !(x > lo) : !(x >= lo))
        return std::string("must be ") + (lo_open ? "> " : ">= ") + format(lo) + ", got " + format(x);
      if (hi_open ? !(x < hi) : !(x <= hi))
        return std::string("must be ") + (hi_open ? "< " : "<= ") + format(hi) + ", got " + format(x);
    }
    return {};
  }

  static std::string format(double x) {
    // shortest form that reads back as x
    char buf[32];
    for (int p = 1; p <= 17; ++p) {
      std::snprintf(buf, sizeof buf, "%.*g", p, x);
      if (std::strtod(buf, nullptr) == x) break;
    }
    return buf;
  }
};

/// Builder of a field table (set-up time only).
template <class S>
class FieldTable {
 public:
  using Struct = S;

  /// Add member `m` of S under `name`.
  template <class T>
  FieldInfo<S>& add(const char* name, T S::*m, const char* unit, const char* doc) {
    FieldInfo<S> f;
    f.name = name;
    f.key = name;
    f.unit = unit;
    f.doc = doc;
    if constexpr (std::is_same_v<T, double>) {
      f.type = FieldType::kReal;
      f.get = [m](const S& s, double* v) { v[0] = s.*m; };
      f.set = [m](S& s, const double* v) { s.*m = v[0]; };
    } else if constexpr (std::is_same_v<T, bool>) {
      f.type = FieldType::kBool;
      f.lo = 0.0;
      f.hi = 1.0;
      f.get = [m](const S& s, double* v) { v[0] = (s.*m) ? 1.0 : 0.0; };
      f.set = [m](S& s, const double* v) { s.*m = v[0] != 0.0; };
    } else if constexpr (std::is_same_v<T, int>) {
      f.type = FieldType::kInt;
      f.lo = static_cast<double>(std::numeric_limits<int>::min());
      f.hi = static_cast<double>(std::numeric_limits<int>::max());
      f.get = [m](const S& s, double* v) { v[0] = static_cast<double>(s.*m); };
      f.set = [m](S& s, const double* v) { s.*m = static_cast<int>(v[0]); };
    } else if constexpr (std::is_enum_v<T>) {
      f.type = FieldType::kEnum;
      f.get = [m](const S& s, double* v) { v[0] = static_cast<double>(static_cast<int>(s.*m)); };
      f.set = [m](S& s, const double* v) { s.*m = static_cast<T>(static_cast<int>(v[0])); };
    } else {
      static_assert(T::ColsAtCompileTime == 1 && T::RowsAtCompileTime > 0,
                    "FieldTable: unsupported member type (double, int, bool, enum, fixed Eigen vector)");
      f.type = FieldType::kVector;
      f.size = T::RowsAtCompileTime;
      f.get = [m](const S& s, double* v) {
        for (int i = 0; i < T::RowsAtCompileTime; ++i) v[i] = (s.*m)(i);
      };
      f.set = [m](S& s, const double* v) {
        for (int i = 0; i < T::RowsAtCompileTime; ++i) (s.*m)(i) = v[i];
      };
    }
    fields_.push_back(std::move(f));
    return fields_.back();
  }

  std::vector<FieldInfo<S>> take() { return std::move(fields_); }

 private:
  std::vector<FieldInfo<S>> fields_;
};

/// Adds member `member` of the table's struct under its own name.
#define RUNSIM_FIELD(table, member, unit, doc) \
  (table).add(#member, &std::remove_reference_t<decltype(table)>::Struct::member, unit, doc)

/// Largest vector a field may hold (for the fixed buffers below).
inline constexpr int kMaxFieldSize = 16;

/// Check every field of s against its table entry; throws std::invalid_argument
/// "<struct_name>.<field>: must be ..., got ..." for the first bad one.
template <class S>
void validate_fields(const S& s, const std::vector<FieldInfo<S>>& fields, const char* struct_name) {
  double v[kMaxFieldSize];
  for (const auto& f : fields) {
    f.get(s, v);
    const std::string why = f.check(v);
    if (!why.empty()) throw std::invalid_argument(std::string(struct_name) + "." + f.name + ": " + why);
  }
}

}  // namespace runsim
