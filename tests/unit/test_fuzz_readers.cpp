// SPDX-License-Identifier: GPL-3.0-or-later
// The two readers of what a user (or a damaged disk) hands the program, on random and mutated
// inputs with a fixed seed (every failure is reproducible from its case number):
//  - the configuration reader (load_config): mutated TOML texts built from the example files and
//    random --set overrides either resolve or throw ConfigError, never another exception and
//    never a crash; a resolved configuration reads back from its own TOML. Some of the same go
//    through `ringfrag config`, which must exit with status 0 or 2.
//  - the journal reader (read_journals): mutated lines of a real campaign's journal never make it
//    throw; every line is either a valid record of the plan or skipped and counted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "ringfrag/app/program_parameters.hpp"
#include "ringfrag/common/config.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/compare/campaign_store.hpp"
#include "ringfrag/compare/sweep.hpp"
#include "ringfrag/dem/dem_method.hpp"
#ifdef RINGFRAG_HAVE_FEM
#include "ringfrag/fem/fem_method.hpp"
#endif
#include "support/ringfrag_cli.hpp"

using namespace ringfrag;

namespace {

constexpr std::uint32_t kSeed = 20261218;

MethodRegistry all_methods() {
  MethodRegistry methods;
  methods.add(dem::dem_method());
#ifdef RINGFRAG_HAVE_FEM
  methods.add(fem::fem_method());
#endif
  return methods;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Random choices over one generator.
struct Random {
  std::mt19937 engine{kSeed};
  std::size_t below(std::size_t n) {
    return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(engine);
  }
  bool chance(double p) { return std::uniform_real_distribution<double>(0, 1)(engine) < p; }
  template <class T>
  const T& pick(const std::vector<T>& v) {
    return v[below(v.size())];
  }
  char byte() { return static_cast<char>(below(256)); }
};

/// Values a user might write, and some no user should.
const std::vector<std::string> kValues = {"0",
                                          "1",
                                          "-1",
                                          "0.5",
                                          "1e300",
                                          "-1e300",
                                          "1e999",
                                          "-1e-400",
                                          "nan",
                                          "-nan",
                                          "inf",
                                          "-inf",
                                          "+inf",
                                          "9223372036854775807",
                                          "9223372036854775808",
                                          "-9223372036854775809",
                                          "99999999999999999999999999",
                                          "0x7fffffffffffffff",
                                          "0o777",
                                          "0b101",
                                          "1_000",
                                          "1__0",
                                          "true",
                                          "false",
                                          "True",
                                          "\"dem\"",
                                          "\"fem\"",
                                          "\"\"",
                                          "'x'",
                                          "\"\\u0000\"",
                                          "\"\\q\"",
                                          "[]",
                                          "[1, 2, 3]",
                                          "[0.1, 0.2]",
                                          "[1, [2]]",
                                          "[\"a\"]",
                                          "[nan]",
                                          "[1e999]",
                                          "[,]",
                                          "{}",
                                          "{ a = 1 }",
                                          "1979-05-27T07:32:00Z",
                                          "07:32:00",
                                          "'''multi\nline'''",
                                          "\"unterminated",
                                          "=",
                                          "[[",
                                          "]]",
                                          "\xff\xfe",
                                          "1.",
                                          ".5",
                                          "1e",
                                          "--1",
                                          "0.1.2",
                                          "[0.3, 0.2]",
                                          "[0.1,]"};

/// Keys from the registry, open-table keys and garbage.
std::vector<std::string> candidate_keys(const ParameterRegistry& registry) {
  std::vector<std::string> keys;
  for (const ParameterSpec& spec : registry.specs()) keys.push_back(spec.name);
  for (const OpenTableSpec& table : registry.open_tables()) {
    keys.push_back(table.prefix + ".x.method");
    keys.push_back(table.prefix + ".x.set.ring.R");
    keys.push_back(table.prefix + ".x");
    keys.push_back(table.prefix);
  }
  for (const char* garbage : {"", "ring", "ring.", ".R", "ring..R", "ring.R.x", "no.such.key",
                              "RING.R", " ring.R", "ring.R ", "\"ring\".R", "ring.R=1"})
    keys.push_back(garbage);
  return keys;
}

std::string random_override(Random& random, const std::vector<std::string>& keys) {
  std::string value = random.pick(kValues);
  if (random.chance(0.1)) value = std::string(1 + random.below(8), random.byte());
  if (random.chance(0.05)) return random.pick(keys);  // no '='
  return random.pick(keys) + "=" + value;
}

/// One mutation of a TOML text: a byte changed, inserted or removed, a line removed, duplicated
/// or cut, or the value of a `key = value` line replaced.
std::string mutate_toml(std::string text, Random& random) {
  const std::string alphabet = "[]{}=\".,#'\n \t-+0123456789eEnaifx_\\";
  switch (random.below(7)) {
    case 0:
      if (!text.empty())
        text[random.below(text.size())] =
            random.pick(std::vector<char>(alphabet.begin(), alphabet.end()));
      break;
    case 1:
      text.insert(random.below(text.size() + 1), 1,
                  random.chance(0.5) ? alphabet[random.below(alphabet.size())] : random.byte());
      break;
    case 2:
      if (!text.empty()) {
        const std::size_t at = random.below(text.size());
        text.erase(at, 1 + random.below(16));
      }
      break;
    case 3:
      text.resize(random.below(text.size() + 1));
      break;
    default: {
      std::vector<std::string> lines;
      std::stringstream stream(text);
      for (std::string line; std::getline(stream, line);) lines.push_back(line);
      if (lines.empty()) break;
      const std::size_t k = random.below(lines.size());
      const auto eq = lines[k].find('=');
      if (eq != std::string::npos && random.chance(0.7))
        lines[k] = lines[k].substr(0, eq + 1) + " " + random.pick(kValues);
      else if (random.chance(0.5))
        lines.insert(lines.begin() + static_cast<long>(k), lines[k]);
      else
        lines.erase(lines.begin() + static_cast<long>(k));
      text.clear();
      for (const std::string& line : lines) text += line + "\n";
    }
  }
  return text;
}

struct ConfigCase {
  std::string text;
  std::vector<std::string> overrides;
};

std::vector<ConfigCase> config_cases(std::size_t n, const ParameterRegistry& registry,
                                     Random& random) {
  std::vector<std::string> bases;
  for (const auto& e : std::filesystem::directory_iterator(RINGFRAG_SOURCE_DIR "/examples"))
    if (e.path().extension() == ".toml") bases.push_back(read_text(e.path()));
  bases.push_back(Config(registry).to_toml(true));  // every key
  bases.push_back("");
  const std::vector<std::string> keys = candidate_keys(registry);
  std::vector<ConfigCase> cases;
  for (std::size_t c = 0; c < n; ++c) {
    ConfigCase one;
    one.text = random.pick(bases);
    const std::size_t mutations = random.below(4);
    for (std::size_t m = 0; m < mutations; ++m) one.text = mutate_toml(one.text, random);
    const std::size_t sets = random.below(4);
    for (std::size_t s = 0; s < sets; ++s) one.overrides.push_back(random_override(random, keys));
    cases.push_back(std::move(one));
  }
  return cases;
}

std::string describe(std::size_t number, const ConfigCase& c) {
  std::string text = "case " + std::to_string(number) + ", overrides:";
  for (const std::string& o : c.overrides) text += " [" + o + "]";
  return text + "\nfile:\n" + c.text.substr(0, 2000);
}

}  // namespace

TEST(FuzzReaders, TheConfigurationReaderResolvesOrThrowsConfigError) {
  const MethodRegistry methods = all_methods();
  const ParameterRegistry registry = ringfrag::app::program_parameters(methods);
  Random random;
  const std::string dir = ringfrag::testing::scratch_dir("fuzz", "config");
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/case.toml";
  std::size_t resolved = 0, refused = 0;
  const std::vector<ConfigCase> cases = config_cases(10000, registry, random);
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const ConfigCase& c = cases[k];
    std::ofstream(file, std::ios::trunc | std::ios::binary) << c.text;
    try {
      const Config config = load_config(registry, file, c.overrides);
      ++resolved;
      // What the program records of a configuration (sweep.toml, config.toml) reads back alike.
      std::ofstream(file, std::ios::trunc) << config.to_toml(true);
      const Config again = load_config(registry, file, {});
      for (const ParameterSpec& spec : registry.specs())
        ASSERT_EQ(again.value_text(spec.name), config.value_text(spec.name))
            << spec.name << " of " << describe(k, c);
    } catch (const ConfigError&) {
      ++refused;
    } catch (const std::exception& e) {
      ADD_FAILURE() << typeid(e).name() << ": " << e.what() << "\n" << describe(k, c);
    }
  }
  // Both outcomes are exercised (the seed is fixed, so these counts are too).
  EXPECT_GT(resolved, 200u);
  EXPECT_GT(refused, 200u);

  // Through the executable: `ringfrag config FILE --set …` resolves (0) or refuses (2). Every
  // process starts MPI (about 1 s on the 2-core test machine), so these are few, four at a time:
  // the reader they run is the one above.
  constexpr std::size_t kThroughCli = 24;
  std::string scripts;
  for (std::size_t n = 0; n < kThroughCli; ++n) {
    const std::size_t k = n * (cases.size() / kThroughCli);
    const ConfigCase& c = cases[k];
    const std::string case_file = dir + "/cli_" + std::to_string(k) + ".toml";
    std::ofstream(case_file, std::ios::binary) << c.text;
    std::string command = std::string(RINGFRAG_BINARY) + " config " + case_file;
    for (const std::string& o : c.overrides) {
      if (o.find('\0') != std::string::npos) continue;  // no argument can hold it
      // Single-quoted for the shell (a quote inside closes, escapes and reopens).
      command += " --set '";
      for (char ch : o) command += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
      command += "'";
    }
    const std::string script = dir + "/cli_" + std::to_string(k) + ".sh";
    std::ofstream(script) << command << " > /dev/null 2>&1\necho " << k << " $?\n";
    scripts += script + "\n";
  }
  std::ofstream(dir + "/scripts") << scripts;
  FILE* pipe = popen(("xargs -P 4 -n 1 sh < " + dir + "/scripts").c_str(), "r");
  std::size_t answered = 0;
  for (int k = 0, status = 0; std::fscanf(pipe, "%d %d", &k, &status) == 2; ++answered)
    EXPECT_TRUE(status == 0 || status == 2)
        << "status " << status << "\n"
        << describe(static_cast<std::size_t>(k), cases[static_cast<std::size_t>(k)]);
  pclose(pipe);
  EXPECT_EQ(answered, kThroughCli);
  std::filesystem::remove_all(dir);
}

namespace {

/// One mutation of a journal line: bytes changed, inserted, removed or cut, or (on its JSON) a
/// field removed, given another value, or an array grown or shrunk.
std::string mutate_line(const std::string& line, Random& random) {
  nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || random.chance(0.4)) {
    std::string text = line;
    const std::size_t n = 1 + random.below(4);
    for (std::size_t m = 0; m < n && !text.empty(); ++m) {
      const std::size_t at = random.below(text.size());
      switch (random.below(4)) {
        case 0:
          text[at] = random.byte();
          break;
        case 1:
          text.insert(at, 1, random.byte());
          break;
        case 2:
          text.erase(at, 1 + random.below(8));
          break;
        default:
          text.resize(at);
      }
    }
    std::replace(text.begin(), text.end(), '\n', ' ');
    return text;
  }
  const std::vector<nlohmann::json> values = {nullptr,
                                              true,
                                              -1,
                                              0,
                                              1,
                                              2,
                                              3,
                                              4,
                                              255,
                                              999,
                                              18446744073709551615ull,
                                              -9223372036854775807ll,
                                              0.5,
                                              -0.5,
                                              1e308,
                                              -1e308,
                                              0.3,
                                              0.05,
                                              "",
                                              "failed",
                                              "finished",
                                              "instability",
                                              "error",
                                              nlohmann::json::array(),
                                              nlohmann::json::array({0, 1}),
                                              nlohmann::json::object(),
                                              nlohmann::json::array({1e308, -1.0}),
                                              nlohmann::json::object({{"failure", "error"}})};
  const std::size_t n = 1 + random.below(3);
  for (std::size_t m = 0; m < n; ++m) {
    if (!j.is_object() || j.empty()) break;
    auto it = j.begin();
    std::advance(it, static_cast<long>(random.below(j.size())));
    const std::string key = it.key();
    switch (random.below(4)) {
      case 0:
        j.erase(key);
        break;
      case 1:
        if (j[key].is_array() && !j[key].empty())
          j[key].erase(random.below(j[key].size()));
        else
          j[key] = random.pick(values);
        break;
      case 2:
        if (j[key].is_array())
          j[key].push_back(random.pick(values));
        else
          j[key] = random.pick(values);
        break;
      default:
        if (j[key].is_array() && !j[key].empty())
          j[key][random.below(j[key].size())] = random.pick(values);
        else
          j[key] = random.pick(values);
    }
  }
  if (random.chance(0.05)) j = {{"campaign", random.pick(values)}};
  return j.dump();
}

}  // namespace

TEST(FuzzReaders, TheJournalReaderSkipsAndCountsWhatIsNoRecordOfThePlan) {
  // A small real campaign, once: its journal lines are the seeds of the mutations.
  MethodRegistry methods;
  methods.add(dem::dem_method());
  const ParameterRegistry registry = ringfrag::app::program_parameters(methods);
  const Config config = load_config(
      registry, std::nullopt,
      {"ring.R=8", "ring.thickness=0.3", "run.t_max=2", "run.t_min=0", "sweep.thicknesses=[0.3]",
       "sweep.strain_rates=[0.05,2]", "sweep.realizations=2", "sweep.workers=1"});
  const std::string dir = ringfrag::testing::scratch_dir("fuzz", "journal");
  compare::run_sweep(config, dir, methods, {});
  const compare::SweepPlan plan = compare::SweepPlan::from_config(config);
  std::vector<std::string> real;
  {
    std::ifstream in(dir + "/journal.0.jsonl");
    for (std::string line; std::getline(in, line);) real.push_back(line);
  }
  ASSERT_EQ(real.size(), 1 + plan.points.size());  // the header, then one line per run
  const std::string header = real.front();
  real.erase(real.begin());
  // A failed run's line too, journalled by the same campaign.
  compare::CampaignIdentity identity;
  const nlohmann::json header_line = nlohmann::json::parse(header);
  for (const auto& [key, text] : header_line.at("campaign").items())
    identity.emplace_back(key, text.get<std::string>());
  compare::FailedRun failed;
  failed.point = plan.points[1];
  failed.failure = {compare::FailureKind::instability, "at step 7"};
  failed.retry = compare::RunFailure{compare::FailureKind::error, "again"};
  failed.wall_time_s = 1.0;
  {
    const std::string scratch = dir + "/failed";
    std::filesystem::create_directories(scratch);
    compare::Journal(scratch + "/journal.0.jsonl", identity).append(failed);
    std::ifstream in(scratch + "/journal.0.jsonl");
    std::string line;
    std::getline(in, line);  // the header
    std::getline(in, line);
    real.push_back(line);
    std::filesystem::remove_all(scratch);
  }

  Random random;
  std::size_t cases = 0, skipped = 0;
  const std::string journal = dir + "/journal.0.jsonl";
  for (int batch = 0; batch < 40; ++batch) {
    std::vector<std::string> lines;
    for (int k = 0; k < 100; ++k) {
      std::string line = random.pick(real);
      const std::size_t mutations = random.below(3);  // 0: the real line, valid
      for (std::size_t m = 0; m < mutations; ++m) line = mutate_line(line, random);
      if (!line.empty()) lines.push_back(line);
    }
    {
      std::ofstream out(journal, std::ios::trunc | std::ios::binary);
      out << header << "\n";
      for (const std::string& line : lines) out << line << "\n";
    }
    compare::JournalContents contents;
    ASSERT_NO_THROW(contents = compare::read_journals(dir, plan)) << "batch " << batch;
    ASSERT_EQ(contents.files.size(), 1u);
    const compare::JournalFile& file = contents.files[0];
    EXPECT_TRUE(file.identity.has_value()) << "batch " << batch;
    // Every line is counted once, as a valid record or as skipped (a mutation breaks the line's
    // checksum, so none becomes a line of another campaign).
    EXPECT_EQ(file.run_lines, lines.size()) << "batch " << batch;
    EXPECT_EQ(file.foreign_lines, 0U) << "batch " << batch;
    EXPECT_LE(file.invalid_lines, file.run_lines);
    EXPECT_EQ(file.invalid_lines == 0, file.first_invalid.empty());
    EXPECT_LE(contents.runs.done(), plan.points.size());
    for (const auto& [id, r] : contents.runs.finished) {
      ASSERT_LT(id, plan.points.size());
      EXPECT_EQ(r.point.thickness, plan.points[id].thickness);
      EXPECT_EQ(r.point.rate, plan.points[id].rate);
      EXPECT_EQ(r.point.seed, plan.points[id].seed);
      EXPECT_EQ(r.fragment_type.size(), r.fragment_mass.size());
      EXPECT_EQ(r.fragment_powder.size(), r.fragment_mass.size());
      for (double m : r.fragment_mass) EXPECT_TRUE(std::isfinite(m) && m >= 0);
      for (auto t : r.fragment_type) EXPECT_TRUE(t >= 0 && t <= 3);
    }
    for (const auto& [id, f] : contents.runs.failed) ASSERT_LT(id, plan.points.size());
    cases += lines.size();
    skipped += file.invalid_lines;
    EXPECT_EQ(compare::journal_warnings(file, plan.campaign_id).empty(),
              file.invalid_lines == 0 && file.foreign_lines == 0);
  }
  EXPECT_GE(cases, 3900u);
  EXPECT_GT(skipped, cases / 3) << "the mutations reach the checks";
  EXPECT_LT(skipped, cases) << "valid lines pass";

  // A journal that ends in a line cut short (a kill during the write) reads without counting it.
  {
    std::ofstream out(journal, std::ios::trunc | std::ios::binary);
    out << header << "\n" << real[0] << "\n" << real[1].substr(0, real[1].size() / 2);
  }
  const compare::JournalContents cut = compare::read_journals(dir, plan);
  EXPECT_EQ(cut.files[0].run_lines, 1u);
  EXPECT_EQ(cut.files[0].invalid_lines, 0u);
  EXPECT_EQ(cut.runs.done(), 1u);

  // `ringfrag analyze` on mutated journals: status 0, the runs it could read.
  for (int k = 0; k < 5; ++k) {
    std::ofstream out(journal, std::ios::trunc | std::ios::binary);
    out << header << "\n";
    for (int l = 0; l < 20; ++l) out << mutate_line(random.pick(real), random) << "\n";
    out.close();
    const auto analyzed = ringfrag::testing::run_ringfrag_captured("analyze " + dir);
    EXPECT_EQ(analyzed.status, 0) << analyzed.output;
  }
  std::filesystem::remove_all(dir);
}
