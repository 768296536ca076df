// parabench_spectral: spectral radius, algorithmic damping and period error of one integrator,
// measured on the linear SDOF and from its closed form (para::spectral, integrators/spectral.hpp),
// as JSON on stdout (docs/integrators.md §1.12).
//   parabench_spectral --integrator NAME [--PARAM VALUE ...] [--xi X] --omega-h 0.01,0.1,1
// Bad input: a message naming the option on stderr, exit 2.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "para/params.hpp"
#include "register.hpp"
#include "spectral.hpp"

namespace {

using para::InputError;

const char* const kUsage =
    "usage: parabench_spectral --integrator NAME [--PARAM VALUE ...] [--xi X] --omega-h O1,O2,...\n"
    "  Measures the amplification matrix of integrator NAME (made as parabench makes it; PARAM\n"
    "  are its parameters, see parabench --help-integrator NAME) on m u'' + 2 xi omega u' +\n"
    "  omega^2 u = 0 at each Omega = omega h, and at Omega = 1e6 for rho_inf, and prints the\n"
    "  spectral radius, algorithmic damping ratio and period error, measured and from the closed\n"
    "  form (null if the integrator has none), as JSON. --xi: damping ratio (default 0).\n";

struct Options {
  std::string integrator;
  para::ParamSet params;
  double xi = 0;
  std::vector<double> omegas;
  bool help = false;
};

/// A finite number, the whole of `text`; else an InputError naming `option`.
double parse_number(const std::string& option, const std::string& text) {
  double x = 0;
  const char* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, x);
  if (text.empty() || ec != std::errc() || p != end || !std::isfinite(x))
    throw InputError("--" + option + " '" + text + "': expected a finite number");
  return x;
}

Options parse(const std::vector<std::string>& args) {
  Options o;
  bool xi_given = false, omegas_given = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h") {
      o.help = true;
      continue;
    }
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0)
      throw InputError("unexpected argument '" + arg + "' (options are --NAME VALUE)");
    std::string key = arg.substr(2), value;
    if (const auto eq = key.find('='); eq != std::string::npos) {
      value = key.substr(eq + 1);
      key.resize(eq);
    } else {
      if (i + 1 >= args.size()) throw InputError("--" + key + " needs a value");
      value = args[++i];
    }
    const std::string k = para::normalize_key(key);
    if (k == "integrator") {
      if (!o.integrator.empty()) throw InputError("--integrator given twice");
      if (value.empty()) throw InputError("--integrator needs a name");
      o.integrator = value;
    } else if (k == "xi") {
      if (xi_given) throw InputError("--xi given twice");
      xi_given = true;
      o.xi = parse_number(key, value);
      if (o.xi < 0) throw InputError("--xi '" + value + "': expected a damping ratio >= 0");
    } else if (k == "omega_h") {
      if (omegas_given) throw InputError("--omega-h given twice");
      omegas_given = true;
      std::stringstream list(value);
      for (std::string item; std::getline(list, item, ',');) {
        const double O = parse_number(key, item);
        if (O <= 0) throw InputError("--" + key + " '" + item + "': expected Omega = omega*h > 0");
        o.omegas.push_back(O);
      }
      if (o.omegas.empty() || value.back() == ',')
        throw InputError("--" + key + " '" + value + "': expected a comma-separated list of Omega > 0");
    } else {
      if (o.params.count(key)) throw InputError("--" + key + " given twice");
      o.params[key] = value;  // checked by the registry against the integrator's parameters
    }
  }
  if (o.help) return o;
  if (o.integrator.empty()) throw InputError("--integrator NAME is required");
  if (!omegas_given) throw InputError("--omega-h O1,O2,... is required");
  return o;
}

/// A JSON string literal.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

/// Shortest round-trip text of x; null if it is not finite (NaN: no complex principal root).
std::string number(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, end);
}

std::string props_json(const para::spectral::Props& p) {
  return "{\"rho\": " + number(p.rho) + ", \"xi_bar\": " + number(p.xi_bar) +
         ", \"period_error\": " + number(p.pe) + "}";
}

std::string optional_props_json(const std::optional<para::spectral::Props>& p) {
  return p ? props_json(*p) : "null";
}

void print(std::ostream& out, const para::spectral::Spectrum& s) {
  out << "{\n  \"format\": \"parabench-spectral/1\",\n  \"integrator\": " << quoted(s.integrator)
      << ",\n  \"parameters\": {";
  bool first = true;
  for (const auto& [k, v] : s.description) {
    out << (first ? "" : ",") << "\n    " << quoted(k) << ": " << quoted(v);
    first = false;
  }
  out << "\n  },\n  \"xi\": " << number(s.xi) << ",\n  \"rows\": [";
  first = true;
  for (const auto& r : s.rows) {
    out << (first ? "" : ",") << "\n    {\"omega_h\": " << number(r.omega_h)
        << ", \"measured\": " << props_json(r.measured)
        << ", \"closed_form\": " << optional_props_json(r.closed_form) << "}";
    first = false;
  }
  out << "\n  ],\n  \"rho_inf\": {\"omega_h\": " << number(s.rho_inf.omega_h)
      << ", \"measured\": " << number(s.rho_inf.measured.rho)
      << ", \"closed_form\": " << (s.rho_inf.closed_form ? number(s.rho_inf.closed_form->rho) : "null")
      << "}\n}\n";
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parse(std::vector<std::string>(argv + 1, argv + argc));
    if (o.help) {
      std::cout << kUsage << "  integrators:";
      for (const auto& n : para::integrators().names()) std::cout << " " << n;
      std::cout << "\n";
      return 0;
    }
    print(std::cout, para::spectral::measure_spectrum(o.integrator, o.params, o.xi, o.omegas));
    return 0;
  } catch (const InputError& e) {
    std::cerr << "parabench_spectral: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "parabench_spectral: error: " << e.what() << "\n";
    return 1;
  }
}
