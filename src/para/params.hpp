#pragma once
/// The parameter schema: declared parameters of run components (integrators, problems) and the
/// registry that makes a component from user-given strings (docs/architecture.md §2.8):
///   given {key: text}  →  resolve against the specs  →  ResolvedParams  →  factory.
/// Rules: keys match a spec's name or one of its aliases ('-' and '_' are the same character);
/// an unknown key, an unparsable or non-finite value, a value out of range, a key given twice
/// (e.g. an alias and its name) all throw InputError naming the parameter and the component.
/// Values are never clamped. A parameter that is not given takes its default, or its derived
/// default computed from the parameters declared before it (e.g. Newmark β = ¼(½ + γ)²); a
/// derived default out of range is an error too. The resolved values are what the factory
/// receives and, formatted by format_param(), what the component's describe() echoes.
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "para/excerpt.hpp"
#include "para/status.hpp"

namespace para {

/// Resolved parameters and properties of a run component, as strings (logs, HDF5 /run).
using ParamSet = std::map<std::string, std::string, std::less<>>;

class ResolvedParams;

/// One declared parameter.
struct ParamSpec {
  enum class Kind { Real, Integer, Boolean, Choice };
  using Derived = std::function<double(const ResolvedParams&)>;

  std::string name;
  Kind kind = Kind::Real;
  double default_value = 0;  ///< Real, Integer, Boolean (0/1)
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;  ///< exclusive bounds
  std::string doc;
  std::vector<std::string> aliases;
  std::vector<std::string> choices;  ///< Choice: the allowed values
  std::string default_choice;        ///< Choice: the default
  Derived derived;                   ///< default from earlier parameters (Real only)
  std::string derived_doc;           ///< the rule, for help() and describe()

  /// A real parameter in [min, max] (use open_min()/open_max() for exclusive bounds).
  static ParamSpec real(std::string name, double def, double min, double max, std::string doc);
  /// An integer parameter in [min, max].
  static ParamSpec integer(std::string name, int def, int min, int max, std::string doc);
  /// true/false (also 1/0, yes/no, on/off).
  static ParamSpec boolean(std::string name, bool def, std::string doc);
  /// One of `choices`.
  static ParamSpec choice(std::string name, std::vector<std::string> choices, std::string def,
                          std::string doc);
  /// Adds an alias (another key meaning this parameter).
  ParamSpec& alias(std::string a);
  /// Makes the lower / upper bound exclusive.
  ParamSpec& open_min();
  ParamSpec& open_max();
  /// Default computed from the parameters declared before this one; `rule` documents it.
  ParamSpec& derived_default(Derived f, std::string rule);
  /// "[0.5, 1]", "(0, 1]", "{klu, symmetric}", "true|false".
  std::string range_text() const;
};

/// Shortest clear text of a resolved real: 15 significant digits ("0.3025", "1e-08").
std::string format_param(double x);
/// A time for a message (%.12g): t accumulated over many steps prints as 0.0026, not as
/// 0.00260000000000001; recorded parameters keep format_param's digits.
std::string format_time(double t);

/// Parameters after resolution: every declared one has a value.
class ResolvedParams {
 public:
  /// The component these belong to, e.g. "integrator 'newmark'".
  const std::string& component() const { return component_; }
  /// The value of a Real (or Integer) parameter. Throws std::logic_error if not declared.
  double real(std::string_view name) const;
  int integer(std::string_view name) const;
  bool boolean(std::string_view name) const;
  const std::string& choice(std::string_view name) const;
  /// Whether the user gave it (by its name or an alias).
  bool given(std::string_view name) const;
  /// The key the user used ("alpha" for γ given as alpha); empty if not given.
  const std::string& given_as(std::string_view name) const;
  /// name → canonical text of every parameter (format_param for numbers).
  ParamSet as_param_set() const;
  /// Names in declaration order.
  std::vector<std::string> names() const;

 private:
  friend ResolvedParams resolve_params(std::string component, const std::vector<ParamSpec>& specs,
                                       const ParamSet& given);
  struct Entry {
    std::string name;
    ParamSpec::Kind kind;
    double value = 0;
    std::string text;
    bool given = false;
    std::string given_as;
  };
  const Entry& entry(std::string_view name) const;
  std::string component_;
  std::vector<Entry> entries_;
};

/// A real number as typed: an optional sign, then digits with an optional fraction and exponent
/// ("1e-3", "+2", ".5"). No spaces, no hexadecimal, no "inf" or "nan"; nullopt for anything else
/// or a value outside the range of a double.
std::optional<double> parse_decimal(std::string_view text);
/// An integer as typed: an optional sign, then decimal digits; nullopt otherwise or out of range.
std::optional<long long> parse_decimal_integer(std::string_view text);

/// A parameter key with '-' read as '_' ("rho-inf" → "rho_inf"): the form keys are compared in.
std::string normalize_key(std::string_view key);

/// Index of the spec whose name or one of whose aliases is `key` ('-' = '_'), or -1.
int find_spec(const std::vector<ParamSpec>& specs, std::string_view key);

/// Resolves `given` against `specs` for `component` (see the rules at the top of this file).
ResolvedParams resolve_params(std::string component, const std::vector<ParamSpec>& specs,
                              const ParamSet& given);

/// Checks a spec list at registration: unique names and aliases, defaults inside their ranges.
/// Throws std::logic_error (a programming error, not user input).
void check_specs(const std::string& component, const std::vector<ParamSpec>& specs);

/// How a component's parameters are given on the command line: `--name VALUE` (integrators) or
/// `--set name=VALUE` (problems).
enum class ParamSyntax { Option, Set };

/// Help text of one component: its doc, then one line per parameter, written as it is given.
std::string params_help(const std::string& name, const std::string& doc, const std::vector<ParamSpec>& specs,
                        ParamSyntax syntax = ParamSyntax::Option);

/// Named factories of T with declared parameters (integrators(), problems()).
template <class T>
class Registry {
 public:
  using Factory = std::function<std::unique_ptr<T>(const ResolvedParams&)>;

  /// `kind` names the family in messages ("integrator", "problem"); `syntax` is how its
  /// parameters are given (help texts show them so).
  explicit Registry(std::string kind, ParamSyntax syntax = ParamSyntax::Option)
      : kind_(std::move(kind)), syntax_(syntax) {}

  /// Registers `name`. Throws std::logic_error on a duplicate name or inconsistent specs.
  void add(std::string name, std::vector<ParamSpec> specs, Factory make, std::string doc) {
    if (entries_.count(name)) throw std::logic_error(kind_ + " '" + name + "' registered twice");
    check_specs(label(name), specs);
    entries_.emplace(std::move(name), Entry{std::move(specs), std::move(make), std::move(doc)});
  }
  /// Registers `alias` as another name of the registered `name` ("genalpha" for
  /// "generalized_alpha"). Throws std::logic_error on a clash or an unknown name.
  void alias(std::string alias, const std::string& name) {
    if (entries_.count(alias) || aliases_.count(alias))
      throw std::logic_error(kind_ + " alias '" + alias + "' clashes");
    if (!entries_.count(name))
      throw std::logic_error(kind_ + " alias '" + alias + "' of unknown '" + name + "'");
    aliases_.emplace(std::move(alias), name);
  }
  /// The registered name of `name` or of one of its aliases (unchanged if neither).
  std::string canonical(std::string_view name) const {
    const auto it = aliases_.find(name);
    return it == aliases_.end() ? std::string(name) : it->second;
  }
  /// Resolves `given` for `name` without making anything (the CLI's --help and dry runs).
  ResolvedParams resolve(std::string_view name, const ParamSet& given) const {
    const Entry& e = find(name);
    return resolve_params(label(name), e.specs, given);
  }
  /// Resolves `given` and calls the factory. Throws InputError on an unknown name or bad input.
  std::unique_ptr<T> make(std::string_view name, const ParamSet& given) const {
    const Entry& e = find(name);
    return e.make(resolve_params(label(name), e.specs, given));
  }
  bool contains(std::string_view name) const { return entries_.count(canonical(name)) > 0; }
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& [k, v] : entries_) n.push_back(k);
    return n;
  }
  const std::vector<ParamSpec>& specs(std::string_view name) const { return find(name).specs; }
  /// Every registered name with its doc and parameters.
  std::string help() const {
    std::string out;
    for (const auto& [k, v] : entries_) out += params_help(k + also(k), v.doc, v.specs, syntax_) + "\n";
    return out;
  }
  /// One registered name.
  std::string help(std::string_view name) const {
    const Entry& e = find(name);
    return params_help(canonical(name) + also(canonical(name)), e.doc, e.specs, syntax_);
  }

 private:
  struct Entry {
    std::vector<ParamSpec> specs;
    Factory make;
    std::string doc;
  };
  std::string label(std::string_view name) const { return kind_ + " '" + canonical(name) + "'"; }
  /// " (also: a, b)" for a name with aliases.
  std::string also(const std::string& name) const {
    std::string a;
    for (const auto& [k, v] : aliases_)
      if (v == name) a += (a.empty() ? "" : ", ") + k;
    return a.empty() ? a : " (also: " + a + ")";
  }
  const Entry& find(std::string_view name) const {
    const auto it = entries_.find(canonical(name));
    if (it == entries_.end()) {
      std::string known;
      for (const auto& [k, v] : entries_) known += (known.empty() ? "" : ", ") + k;
      throw InputError("unknown " + kind_ + " '" + excerpt(name) + "' (known: " + known + ")");
    }
    return it->second;
  }
  std::string kind_;
  ParamSyntax syntax_;
  std::map<std::string, Entry, std::less<>> entries_;
  std::map<std::string, std::string, std::less<>> aliases_;  ///< alias → registered name
};

}  // namespace para
