#pragma once
/// @file
/// A solve's options as a flat list of named values. `SolverSummary::options` is one; the
/// method registry compares two to refuse a choice a method does not use; the JSON writer
/// (solvers/summary_json.hpp) nests the names back into objects. Header-only, no dependency.

#include <charconv>
#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

namespace dd_opt {

/// One option's value: a flag, an integer, a real number or a name.
using OptionValue = std::variant<bool, long long, double, std::string>;

/// The value as text: `true`/`false`; the integer; the shortest decimal that reads back as the
/// same double, with ".0" when it would otherwise read as an integer (`inf`, `-inf`, `nan` as
/// such); a name in double quotes.
inline std::string to_string(const OptionValue& value) {
  struct Text {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(long long i) const { return std::to_string(i); }
    std::string operator()(double d) const {
      if (std::isnan(d)) return "nan";
      if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
      char buf[32];
      const auto end = std::to_chars(buf, buf + sizeof buf, d).ptr;
      std::string s(buf, end);
      if (s.find_first_of(".e") == std::string::npos) s += ".0";
      return s;
    }
    std::string operator()(const std::string& s) const { return '"' + s + '"'; }
  };
  return std::visit(Text{}, value);
}

/// Named option values, in the order they were added. A name is the path of members that
/// holds the value, joined by '.', as in the options structs: "history",
/// "stopping.gradient_tolerance", "fallback.max_shifts".
class OptionRecord {
 public:
  struct Entry {
    std::string name;
    OptionValue value;
    bool operator==(const Entry&) const = default;
  };

  /// Appends `name` = `value`: a bool, any integer, any floating-point number, or text.
  template <class T>
  void add(std::string name, const T& value) {
    if constexpr (std::is_same_v<T, bool>)
      entries_.push_back({std::move(name), OptionValue(value)});
    else if constexpr (std::is_integral_v<T>)
      entries_.push_back({std::move(name), OptionValue(static_cast<long long>(value))});
    else if constexpr (std::is_floating_point_v<T>)
      entries_.push_back({std::move(name), OptionValue(static_cast<double>(value))});
    else if constexpr (std::is_convertible_v<const T&, std::string_view>)
      entries_.push_back({std::move(name), OptionValue(std::string(std::string_view(value)))});
    else
      static_assert(sizeof(T) == 0, "an option value is a bool, an integer, a real number or text");
  }
  /// Appends every entry of `group`, its name prefixed by `prefix` and '.'.
  void add_group(std::string_view prefix, const OptionRecord& group) {
    for (const Entry& e : group.entries_) entries_.push_back({std::string(prefix) + '.' + e.name, e.value});
  }

  /// The entry named `name`; nullptr if there is none.
  const OptionValue* find(std::string_view name) const {
    for (const Entry& e : entries_)
      if (e.name == name) return &e.value;
    return nullptr;
  }
  /// The value named `name` if it holds a `T` (bool, long long, double or std::string); nullptr otherwise.
  template <class T>
  const T* get(std::string_view name) const {
    const OptionValue* v = find(name);
    return v ? std::get_if<T>(v) : nullptr;
  }
  /// The entries named `name` or under it ("coarse_basis" selects "coarse_basis.rows" and
  /// "coarse_basis.cols"), names unchanged; empty if there is none.
  OptionRecord select(std::string_view name) const {
    OptionRecord out;
    for (const Entry& e : entries_) {
      const std::string_view n = e.name;
      if (n == name || (n.size() > name.size() && n.substr(0, name.size()) == name && n[name.size()] == '.'))
        out.entries_.push_back(e);
    }
    return out;
  }

  const std::vector<Entry>& entries() const { return entries_; }
  bool empty() const { return entries_.empty(); }
  std::size_t size() const { return entries_.size(); }

  /// "name=value, name=value, ..." with the values as `to_string(OptionValue)` writes them.
  std::string to_string() const {
    std::string out;
    for (const Entry& e : entries_) {
      if (!out.empty()) out += ", ";
      out += e.name + '=' + dd_opt::to_string(e.value);
    }
    return out;
  }

  bool operator==(const OptionRecord&) const = default;

 private:
  std::vector<Entry> entries_;
};

}  // namespace dd_opt
