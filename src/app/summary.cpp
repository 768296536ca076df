#include "summary.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace para::app {

namespace {

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (const unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

std::string number(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

/// Builds one JSON object from "key": value pairs.
class Object {
 public:
  Object& raw(const std::string& key, const std::string& json) {
    text_ += (text_.empty() ? "" : ", ") + quote(key) + ": " + json;
    return *this;
  }
  Object& str(const std::string& key, const std::string& v) { return raw(key, quote(v)); }
  Object& num(const std::string& key, double v) { return raw(key, number(v)); }
  Object& boolean(const std::string& key, bool v) { return raw(key, v ? "true" : "false"); }
  Object& integer(const std::string& key, long long v) { return raw(key, std::to_string(v)); }
  std::string json() const { return "{" + text_ + "}"; }

 private:
  std::string text_;
};

std::string array(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + number(v[i]);
  return s + "]";
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  return "unknown";
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

std::vector<double> load_averages() {
  double l[3];
  if (getloadavg(l, 3) != 3) return std::vector<double>(3, std::numeric_limits<double>::quiet_NaN());
  return {l[0], l[1], l[2]};
}

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec + 1e-6 * u.ru_stime.tv_usec;
}

std::string summary_json(const SummaryData& d) {
  Object params;
  for (const auto& [k, v] : d.parameters) params.str(k, v);
  const StepStats& t = d.run.totals;
  Object counters;
  counters.integer("steps", d.run.steps)
      .integer("rejected", d.run.rejected)
      .integer("outputs", d.run.outputs);
  Object timing;
  timing.num("wall", d.wall).num("cpu", d.cpu);
  for (const CounterSpec& c : step_counters()) {  // every counter, in its group (integrator.hpp)
    Object& group = c.summary_group == "timing" ? timing : counters;
    const std::string key(c.summary_key);
    if (c.count)
      group.integer(key, t.*c.count);
    else
      group.num(key, t.*c.value);
  }
  Object qoi;
  for (const QoiValue& q : d.qois) {
    Object o;
    o.num("value", q.value).str("unit", q.unit).str("definition", q.definition);
    if (!std::isnan(q.known)) o.num("known", q.known);
    qoi.raw(q.name, o.json());
  }
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  Object machine;
  machine.str("cpu_model", cpu_model())
      .integer("cores", std::thread::hardware_concurrency())
      .str("host", host)
      .raw("load_start", array(d.load_start))
      .raw("load_end", array(d.load_end));
  Object root;  // "format" first: check_summary_path() recognises a summary by its first bytes
  root.str("format", "parabench-summary/1")
      .str("status", d.status)
      .str("reason", d.reason)
      .integer("exit_code", d.exit_code)
      .num("t_final", d.run.t_final)
      .num("t_end", d.t_end)
      .num("min_dt", d.run.min_dt)
      .raw("parameters", params.json())
      .raw("counters", counters.json())
      .raw("timing", timing.json());
  if (d.energy && d.energy->started()) {
    const EnergyLedger& e = *d.energy;
    Object en;
    en.num("max_error", d.run.max_energy_error)
        .num("final_error", e.energy_error())
        .num("final_balance", e.balance())
        .num("scale", e.energy_scale())
        .num("KE", e.kinetic())
        .num("SE", e.strain())
        .num("W_ext", e.w_ext())
        .num("W_drag", e.w_drag())
        .num("W_damp", e.w_damp())
        .num("W_act", e.w_act())
        .num("peak_energy_ratio", d.run.peak_energy_ratio)
        .num("tolerance", d.energy_tol)
        .boolean("within_tolerance", e.energy_error() <= d.energy_tol);
    root.raw("energy", en.json());
  }
  if (d.steady) {
    Object st;
    st.str("verdict", d.steady->converged ? "converged" : "not_converged")
        .num("ke_ratio", d.steady->ke_ratio)
        .num("ke_tol", d.steady->ke_tol)
        .num("residual_ratio", d.steady->residual_ratio)
        .num("residual_tol", d.steady->residual_tol);
    root.raw("steady", st.json());
  }
  root.raw("qoi", qoi.json()).raw("machine", machine.json()).str("date", utc_now());
  return root.json() + "\n";
}

void write_summary(const std::string& path, const SummaryData& d) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << summary_json(d);
    out.close();
    if (!out) throw std::runtime_error("summary '" + path + "': cannot write " + tmp);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("summary '" + path + "': cannot rename " + tmp + ": " + ec.message());
}

std::string summary_path_for(const std::string& run_file) {
  return std::filesystem::path(run_file).replace_extension(".summary.json").string();
}

}  // namespace para::app
