#include "para/params.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "para/excerpt.hpp"

namespace para {

namespace {

/// `text` without a leading '+', if what follows the sign starts a number (a digit or '.'); nullopt
/// for an empty text, a lone sign, a second sign or anything else before the digits.
std::optional<std::string_view> number_text(std::string_view text) {
  std::string_view t = text;
  std::string_view digits = t;
  if (!t.empty() && t.front() == '+') {
    t.remove_prefix(1);  // std::from_chars reads '-' only
    digits = t;
  } else if (!t.empty() && t.front() == '-') {
    digits = t.substr(1);
  }
  if (digits.empty() || !(std::isdigit(static_cast<unsigned char>(digits.front())) || digits.front() == '.'))
    return std::nullopt;
  return t;
}

}  // namespace

std::optional<double> parse_decimal(std::string_view text) {
  const auto t = number_text(text);
  if (!t) return std::nullopt;
  double x = 0;
  const auto [ptr, ec] = std::from_chars(t->data(), t->data() + t->size(), x, std::chars_format::general);
  if (ec != std::errc() || ptr != t->data() + t->size() || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::optional<long long> parse_decimal_integer(std::string_view text) {
  const auto t = number_text(text);
  if (!t) return std::nullopt;
  long long x = 0;
  const auto [ptr, ec] = std::from_chars(t->data(), t->data() + t->size(), x, 10);
  if (ec != std::errc() || ptr != t->data() + t->size()) return std::nullopt;
  return x;
}

std::string normalize_key(std::string_view k) {
  std::string s(k);
  std::replace(s.begin(), s.end(), '-', '_');
  return s;
}

namespace {

std::string lower(std::string_view k) {
  std::string s(k);
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

const char* kind_name(ParamSpec::Kind k) {
  switch (k) {
    case ParamSpec::Kind::Real:
      return "a real number";
    case ParamSpec::Kind::Integer:
      return "an integer";
    case ParamSpec::Kind::Boolean:
      return "true or false";
    case ParamSpec::Kind::Choice:
      return "one of the listed choices";
  }
  return "?";
}

bool in_range(const ParamSpec& p, double x) {
  const bool lo = p.min_open ? x > p.min : x >= p.min;
  const bool hi = p.max_open ? x < p.max : x <= p.max;
  return lo && hi;
}

std::string label_of(const ParamSpec& p, const std::string& given_as) {
  std::string s = "parameter '" + p.name + "'";
  if (!given_as.empty() && given_as != p.name) s += " (given as '" + given_as + "')";
  return s;
}

}  // namespace

int find_spec(const std::vector<ParamSpec>& specs, std::string_view key) {
  const std::string k = normalize_key(key);
  for (std::size_t i = 0; i < specs.size(); ++i) {
    if (normalize_key(specs[i].name) == k) return static_cast<int>(i);
    for (const auto& a : specs[i].aliases)
      if (normalize_key(a) == k) return static_cast<int>(i);
  }
  return -1;
}

// --- ParamSpec ---------------------------------------------------------------------------

ParamSpec ParamSpec::real(std::string name, double def, double min, double max, std::string doc) {
  ParamSpec p;
  p.name = std::move(name);
  p.kind = Kind::Real;
  p.default_value = def;
  p.min = min;
  p.max = max;
  p.doc = std::move(doc);
  return p;
}

ParamSpec ParamSpec::integer(std::string name, int def, int min, int max, std::string doc) {
  ParamSpec p = real(std::move(name), def, min, max, std::move(doc));
  p.kind = Kind::Integer;
  return p;
}

ParamSpec ParamSpec::boolean(std::string name, bool def, std::string doc) {
  ParamSpec p = real(std::move(name), def ? 1 : 0, 0, 1, std::move(doc));
  p.kind = Kind::Boolean;
  return p;
}

ParamSpec ParamSpec::choice(std::string name, std::vector<std::string> choices, std::string def,
                            std::string doc) {
  ParamSpec p;
  p.name = std::move(name);
  p.kind = Kind::Choice;
  p.choices = std::move(choices);
  p.default_choice = std::move(def);
  p.doc = std::move(doc);
  return p;
}

ParamSpec& ParamSpec::alias(std::string a) {
  aliases.push_back(std::move(a));
  return *this;
}
ParamSpec& ParamSpec::open_min() {
  min_open = true;
  return *this;
}
ParamSpec& ParamSpec::open_max() {
  max_open = true;
  return *this;
}
ParamSpec& ParamSpec::derived_default(Derived f, std::string rule) {
  derived = std::move(f);
  derived_doc = std::move(rule);
  return *this;
}

std::string ParamSpec::range_text() const {
  switch (kind) {
    case Kind::Boolean:
      return "true|false";
    case Kind::Choice: {
      std::string s = "{";
      for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + choices[i];
      return s + "}";
    }
    case Kind::Real:
    case Kind::Integer: {
      auto bound = [](double x) {
        if (std::isinf(x)) return std::string(x < 0 ? "-inf" : "inf");
        return format_param(x);
      };
      return std::string(min_open ? "(" : "[") + bound(min) + ", " + bound(max) + (max_open ? ")" : "]");
    }
  }
  return {};
}

std::string format_param(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.15g", x);
  return buf;
}

std::string format_time(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", t);
  return buf;
}

// --- ResolvedParams ----------------------------------------------------------------------

const ResolvedParams::Entry& ResolvedParams::entry(std::string_view name) const {
  for (const auto& e : entries_)
    if (e.name == name) return e;
  throw std::logic_error(component_ + ": parameter '" + std::string(name) + "' is not declared");
}

double ResolvedParams::real(std::string_view name) const {
  return entry(name).value;
}
int ResolvedParams::integer(std::string_view name) const {
  return static_cast<int>(entry(name).value);
}
bool ResolvedParams::boolean(std::string_view name) const {
  return entry(name).value != 0;
}
const std::string& ResolvedParams::choice(std::string_view name) const {
  const Entry& e = entry(name);
  if (e.kind != ParamSpec::Kind::Choice)
    throw std::logic_error(component_ + ": parameter '" + e.name + "' is not a choice");
  return e.text;
}
bool ResolvedParams::given(std::string_view name) const {
  return entry(name).given;
}
const std::string& ResolvedParams::given_as(std::string_view name) const {
  return entry(name).given_as;
}

ParamSet ResolvedParams::as_param_set() const {
  ParamSet out;
  for (const auto& e : entries_) out[e.name] = e.text;
  return out;
}

std::vector<std::string> ResolvedParams::names() const {
  std::vector<std::string> n;
  for (const auto& e : entries_) n.push_back(e.name);
  return n;
}

// --- resolution --------------------------------------------------------------------------

ResolvedParams resolve_params(std::string component, const std::vector<ParamSpec>& specs,
                              const ParamSet& given) {
  ResolvedParams out;
  out.component_ = std::move(component);
  const std::string& who = out.component_;

  // Map every given key to its spec; unknown keys and double mentions are errors.
  std::vector<std::string> given_key(specs.size());
  std::vector<const std::string*> given_text(specs.size(), nullptr);
  for (const auto& [key, text] : given) {
    const int found = find_spec(specs, key);
    if (found < 0) {
      std::string known;
      for (const auto& p : specs) {
        known += (known.empty() ? "" : ", ") + p.name;
        for (const auto& a : p.aliases) known += " (alias " + a + ")";
      }
      throw InputError(who + ": unknown parameter '" + excerpt(key) + "' (known: " + known + ")");
    }
    if (given_text[found]) {
      throw InputError(who + ": parameter '" + specs[found].name + "' given twice, as '" +
                       excerpt(given_key[found]) + "' and as '" + excerpt(key) + "' (give one of them)");
    }
    given_key[found] = key;
    given_text[found] = &text;
  }

  for (std::size_t i = 0; i < specs.size(); ++i) {
    const ParamSpec& p = specs[i];
    ResolvedParams::Entry e;
    e.name = p.name;
    e.kind = p.kind;
    e.given = given_text[i] != nullptr;
    e.given_as = given_key[i];
    const std::string what = who + ": " + label_of(p, excerpt(e.given_as));
    if (e.given) {
      // The value as typed: a space, a tab or a second sign is an error, not trimmed away.
      const std::string& t = *given_text[i];
      auto bad = [&](const std::string& why) {
        return InputError(what + " = '" + excerpt(t) + "': " + why + " (expected " + kind_name(p.kind) +
                          " in " + p.range_text() + ")");
      };
      switch (p.kind) {
        case ParamSpec::Kind::Real: {
          const std::optional<double> x = parse_decimal(t);
          if (!x) throw bad("not a finite number");
          if (!in_range(p, *x)) throw bad("out of range");
          e.value = *x;
          e.text = format_param(*x);
          break;
        }
        case ParamSpec::Kind::Integer: {
          const std::optional<long long> x = parse_decimal_integer(t);
          if (!x) throw bad("not an integer");
          if (!in_range(p, static_cast<double>(*x))) throw bad("out of range");
          e.value = static_cast<double>(*x);
          e.text = std::to_string(*x);
          break;
        }
        case ParamSpec::Kind::Boolean: {
          const std::string l = lower(t);
          if (l == "true" || l == "1" || l == "yes" || l == "on")
            e.value = 1;
          else if (l == "false" || l == "0" || l == "no" || l == "off")
            e.value = 0;
          else
            throw bad("not a boolean");
          e.text = e.value != 0 ? "true" : "false";
          break;
        }
        case ParamSpec::Kind::Choice: {
          const std::string l = lower(t);
          const auto it = std::find(p.choices.begin(), p.choices.end(), l);
          if (it == p.choices.end()) throw bad("not one of the choices");
          e.text = *it;
          break;
        }
      }
    } else if (p.kind == ParamSpec::Kind::Choice) {
      e.text = p.default_choice;
    } else {
      double x = p.default_value;
      if (p.derived) {
        x = p.derived(out);
        if (!std::isfinite(x) || !in_range(p, x))
          throw InputError(what + ": its default " + p.derived_doc + " = " + format_param(x) +
                           " is out of range " + p.range_text() + "; give it explicitly");
      }
      e.value = x;
      e.text = p.kind == ParamSpec::Kind::Boolean   ? (x != 0 ? "true" : "false")
               : p.kind == ParamSpec::Kind::Integer ? std::to_string(static_cast<long long>(x))
                                                    : format_param(x);
    }
    out.entries_.push_back(std::move(e));
  }
  return out;
}

void check_specs(const std::string& component, const std::vector<ParamSpec>& specs) {
  std::set<std::string> keys;
  for (const auto& p : specs) {
    for (const std::string* k : [&] {
           std::vector<const std::string*> v{&p.name};
           for (const auto& a : p.aliases) v.push_back(&a);
           return v;
         }()) {
      if (!keys.insert(normalize_key(*k)).second)
        throw std::logic_error(component + ": parameter key '" + *k + "' declared twice");
    }
    if (p.kind == ParamSpec::Kind::Choice) {
      if (std::find(p.choices.begin(), p.choices.end(), p.default_choice) == p.choices.end())
        throw std::logic_error(component + ": default of '" + p.name + "' is not one of its choices");
      for (const auto& c : p.choices)
        if (c != lower(c))
          throw std::logic_error(component + ": choices of '" + p.name + "' must be lower case");
    } else if (!p.derived && !in_range(p, p.default_value)) {
      throw std::logic_error(component + ": default of '" + p.name + "' is outside " + p.range_text());
    }
    if (p.derived && p.kind != ParamSpec::Kind::Real)
      throw std::logic_error(component + ": only real parameters can have a derived default ('" + p.name +
                             "')");
  }
}

std::string params_help(const std::string& name, const std::string& doc, const std::vector<ParamSpec>& specs,
                        ParamSyntax syntax) {
  std::string out = name + ": " + doc + "\n";
  const bool set = syntax == ParamSyntax::Set;
  for (const auto& p : specs) {
    out += set ? "  --set " + p.name + "=VALUE" : "  --" + p.name;
    for (const auto& a : p.aliases) out += set ? " (alias " + a + ")" : " (alias --" + a + ")";
    out += "  " + p.range_text() + ", default ";
    if (p.kind == ParamSpec::Kind::Choice)
      out += p.default_choice;
    else if (p.derived)
      out += p.derived_doc;
    else if (p.kind == ParamSpec::Kind::Boolean)
      out += p.default_value != 0 ? "true" : "false";
    else
      out += format_param(p.default_value);
    out += ". " + p.doc + "\n";
  }
  return out;
}

}  // namespace para
