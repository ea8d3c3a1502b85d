// Strict reading of toml++ tables for the input files (private to thetad_verify).
//
// Every error is an InputError "file:line:column: key 'a.b': what is wrong".
// A StrictTable remembers the keys read; finish() rejects any key not read
// (unknown keys are errors, docs/design.md §11).
#pragma once

#include "thetad/verify/simulation.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

namespace thetad::verify::detail {

[[noreturn]] inline void fail_at(const std::string& file, const toml::source_region& src, const std::string& key,
                                 const std::string& what) {
  throw InputError(file, src.begin.line, src.begin.column, key.empty() ? what : "key '" + key + "': " + what);
}

inline toml::table parse_toml_file(const std::filesystem::path& file) {
  try {
    return toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw InputError(file.string(), e.source().begin.line, e.source().begin.column,
                     std::string(e.description()));
  }
}

class StrictTable {
 public:
  StrictTable(const toml::table& t, std::string file, std::string prefix)
      : t_(t), file_(std::move(file)), prefix_(std::move(prefix)) {}

  [[nodiscard]] std::string full(std::string_view key) const {
    return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
  }
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] const toml::table& raw() const { return t_; }

  [[nodiscard]] bool has(std::string_view key) const { return t_.contains(key); }

  const toml::node* node(std::string_view key) {
    used_.insert(std::string(key));
    return t_.get(key);
  }

  [[noreturn]] void fail(std::string_view key, const std::string& what) const {
    const toml::node* n = t_.get(key);
    fail_at(file_, n ? n->source() : t_.source(), full(key), what);
  }

  const toml::node& required(std::string_view key) {
    const toml::node* n = node(key);
    if (!n) fail_at(file_, t_.source(), full(key), "missing required field");
    return *n;
  }

  double number(std::string_view key, double lo = -INFINITY, double hi = INFINITY) {
    return number_of(required(key), key, lo, hi);
  }
  double number_or(std::string_view key, double dflt, double lo = -INFINITY, double hi = INFINITY) {
    const toml::node* n = node(key);
    return n ? number_of(*n, key, lo, hi) : dflt;
  }
  double number_of(const toml::node& n, std::string_view key, double lo, double hi) const {
    double v = 0;
    if (auto f = n.as_floating_point()) {
      v = f->get();
    } else if (auto i = n.as_integer()) {
      v = static_cast<double>(i->get());
    } else {
      fail_at(file_, n.source(), full(key), std::string("expected a number, got ") + type_name(n));
    }
    if (std::isnan(v) || v < lo || v > hi) {
      fail_at(file_, n.source(), full(key), "value " + format(v) + " out of range [" + format(lo) + ", " +
                                                format(hi) + "]");
    }
    return v;
  }
  std::string string(std::string_view key) { return string_of(required(key), key); }
  std::string string_or(std::string_view key, std::string dflt) {
    const toml::node* n = node(key);
    return n ? string_of(*n, key) : dflt;
  }
  std::string string_of(const toml::node& n, std::string_view key) const {
    auto s = n.as_string();
    if (!s) fail_at(file_, n.source(), full(key), std::string("expected a string, got ") + type_name(n));
    return s->get();
  }
  bool boolean_or(std::string_view key, bool dflt) {
    const toml::node* n = node(key);
    if (!n) return dflt;
    auto b = n->as_boolean();
    if (!b) fail_at(file_, n->source(), full(key), std::string("expected a boolean, got ") + type_name(*n));
    return b->get();
  }
  const toml::table* table_or_null(std::string_view key) {
    const toml::node* n = node(key);
    if (!n) return nullptr;
    auto t = n->as_table();
    if (!t) fail_at(file_, n->source(), full(key), std::string("expected a table, got ") + type_name(*n));
    return t;
  }
  const toml::table& table(std::string_view key) {
    const toml::table* t = table_or_null(key);
    if (!t) fail_at(file_, t_.source(), full(key), "missing required table");
    return *t;
  }
  const toml::array* array_or_null(std::string_view key) {
    const toml::node* n = node(key);
    if (!n) return nullptr;
    auto a = n->as_array();
    if (!a) fail_at(file_, n->source(), full(key), std::string("expected an array, got ") + type_name(*n));
    return a;
  }
  const toml::array& array(std::string_view key) {
    const toml::array* a = array_or_null(key);
    if (!a) fail_at(file_, t_.source(), full(key), "missing required array");
    return *a;
  }
  /// A numeric array of exactly `n` entries (n < 0: any length >= 1).
  std::vector<double> numbers(std::string_view key, int n, double lo = -INFINITY, double hi = INFINITY) {
    return numbers_of(array(key), key, n, lo, hi);
  }
  std::vector<double> numbers_of(const toml::array& a, std::string_view key, int n, double lo = -INFINITY,
                                 double hi = INFINITY) const {
    if ((n >= 0 && static_cast<int>(a.size()) != n) || (n < 0 && a.empty())) {
      fail_at(file_, a.source(), full(key),
              "expected " + (n >= 0 ? std::to_string(n) : std::string("at least 1")) + " numbers, got " +
                  std::to_string(a.size()));
    }
    std::vector<double> out;
    out.reserve(a.size());
    for (const auto& e : a) out.push_back(number_of(e, key, lo, hi));
    return out;
  }

  /// Rejects keys that were never read.
  void finish() const {
    for (const auto& [k, v] : t_) {
      if (!used_.count(std::string(k.str()))) {
        fail_at(file_, v.source(), full(k.str()), "unknown key");
      }
    }
  }

  static const char* type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a float";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      case toml::node_type::date: return "a date";
      case toml::node_type::time: return "a time";
      case toml::node_type::date_time: return "a date-time";
      default: return "nothing";
    }
  }
  static std::string format(double v) {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }

 private:
  const toml::table& t_;
  std::string file_;
  std::string prefix_;
  std::set<std::string> used_;
};

}  // namespace thetad::verify::detail
