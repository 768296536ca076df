// The run's work counters are one table (para::step_counters(), integrator.hpp): every counter of
// it accumulates as the table says, reaches the run file (/stats/<name>, total.<name>), the JSON
// summary and, where it has a column or a phrase, the printed summary; docs/run-file.md lists the
// table as the code has it. A counter added to the table is then checked here without a new line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "para/integrator.hpp"
#include "para/io/hdf5_reader.hpp"
#include "para/io/json.hpp"
#include "run_parabench.hpp"

namespace para {
namespace {

namespace fs = std::filesystem;
using test_support::at;
using test_support::contains;
using test_support::fresh_dir;
using test_support::Result;
using test_support::run_parabench;

TEST(Counters, TheTableIsConsistent) {
  std::set<std::string> names, keys;
  for (const CounterSpec& c : step_counters()) {
    EXPECT_TRUE(names.insert(std::string(c.name)).second) << c.name << " twice";
    EXPECT_TRUE(keys.insert(std::string(c.summary_group) + "." + std::string(c.summary_key)).second)
        << c.summary_key << " twice in " << c.summary_group;
    EXPECT_NE(c.count == nullptr, c.value == nullptr) << c.name << ": exactly one field";
    EXPECT_TRUE(c.summary_group == "counters" || c.summary_group == "timing") << c.name;
    EXPECT_TRUE(c.unit == "1" || c.unit == "s") << c.name;
    EXPECT_FALSE(c.meaning.empty()) << c.name;
    // The run-level counters of the summary (steps, rejected, outputs) are not the table's keys.
    for (const char* k : {"steps", "rejected", "outputs", "wall", "cpu"})
      EXPECT_NE(c.summary_key, k) << c.name;
  }
}

TEST(Counters, AccumulationFollowsTheTable) {
  StepStats a, b, zero;
  double k = 1;
  for (const CounterSpec& c : step_counters()) {
    set_counter(a, c, k);
    set_counter(b, c, 10 * k);
    k += 1;
  }
  StepStats sum = a;
  sum += b;
  StepStats kept = b;
  kept += zero;  // a latest counter keeps its value over a step that reports none
  for (const CounterSpec& c : step_counters()) {
    if (c.merge == CounterSpec::Merge::Sum) {
      EXPECT_EQ(counter_value(sum, c), counter_value(a, c) + counter_value(b, c)) << c.name;
    } else {
      EXPECT_EQ(counter_value(sum, c), counter_value(b, c)) << c.name;
      EXPECT_EQ(counter_value(kept, c), counter_value(b, c)) << c.name;
    }
  }
}

TEST(Counters, DocsListTheTableAsTheCodeHasIt) {
  const fs::path doc = fs::path(__FILE__).parent_path().parent_path() / "docs" / "run-file.md";
  std::ifstream in(doc);
  ASSERT_TRUE(in) << doc;
  std::stringstream text;
  text << in.rdbuf();
  const std::string md = text.str();
  const std::string begin = "<!-- counters: begin", end = "<!-- counters: end -->";
  const std::size_t b = md.find(begin), e = md.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  const std::size_t body = md.find('\n', b) + 1;
  EXPECT_EQ(md.substr(body, e - body), counters_markdown())
      << "docs/run-file.md's counter table is not the code's; between the markers it should read:\n"
      << counters_markdown();
}

/// The sum of a /stats column.
double column_sum(const Hdf5Reader& r, const std::string& name) {
  double s = 0;
  for (double x : r.read("/stats/" + name)) s += x;
  return s;
}

TEST(Counters, EveryCounterReachesTheRunFileTheSummaryAndTheRow) {
  const fs::path d = fresh_dir("counters");
  // IDA: an integrator with its own step control, so that every counter has something to count.
  const Result r = run_parabench({"--problem", "pendulum", "--integrator", "ida", "--t-end", "1", "--quiet",
                                  "--out", (d / "run.h5").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const Hdf5Reader file((d / "run.h5").string());
  const json::Value summary = json::parse_file((d / "run.summary.json").string());
  const std::size_t outputs = file.read("/stats/t").size();
  ASSERT_GT(outputs, 10u);
  for (const CounterSpec& c : step_counters()) {
    const std::string name(c.name);
    ASSERT_TRUE(file.exists("/stats/" + name)) << name;
    EXPECT_EQ(file.read("/stats/" + name).size(), outputs) << name;
    const json::Value& in_summary = at(at(summary, std::string(c.summary_group)), std::string(c.summary_key));
    ASSERT_TRUE(in_summary.is_number()) << name;
    if (c.merge == CounterSpec::Merge::Sum) {
      const double total = file.attribute_real("/run", "total." + name);
      EXPECT_NEAR(column_sum(file, name), total, 1e-9 * (1 + std::abs(total))) << name;
      EXPECT_NEAR(in_summary.as_number(), total, 1e-9 * (1 + std::abs(total))) << name;
    } else {
      EXPECT_EQ(in_summary.as_number(), file.read("/stats/" + name).back()) << name;
      EXPECT_NE(in_summary.as_number(), 0) << name << ": IDA reports it";
    }
    if (!c.column.empty()) {
      EXPECT_TRUE(contains(r.out, std::string(c.column))) << name << "\n" << r.out;
    }
    if (!c.own_step_phrase.empty()) {
      EXPECT_TRUE(contains(r.out, std::string(c.own_step_phrase))) << name << "\n" << r.out;
    }
  }
  // The pendulum's IDA run counts Newton iterations, residuals, factorizations and steps.
  for (const char* name : {"newton_iters", "residual_evals", "factorizations", "internal_steps"})
    EXPECT_GT(file.attribute_real("/run", std::string("total.") + name), 0) << name;
}

}  // namespace
}  // namespace para
