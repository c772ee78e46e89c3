// SPDX-License-Identifier: GPL-3.0-or-later
// The parameter registry and configuration: defaults, TOML input, --set overrides, errors.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/suggestion.hpp"

using namespace ringfrag;

namespace {

ParameterRegistry make_registry() {
  ParameterRegistry r;
  declare_mesh_parameters(r);
  r.declare_real_list("test.rates", {0.1, 0.2}, "1", "a list", Range{0.0, {}, true, false});
  r.declare_boolean("test.flag", false, "a flag");
  return r;
}

std::string write_temp(const std::string& text) {
  char name[] = "/tmp/ringfrag_config_XXXXXX";
  const int fd = mkstemp(name);
  close(fd);
  std::ofstream(name) << text;
  return name;
}

std::string error_key(const ParameterRegistry& r, const std::optional<std::string>& file,
                      const std::vector<std::string>& overrides) {
  try {
    load_config(r, file, overrides);
  } catch (const ConfigError& e) {
    return e.key();
  }
  return "<no error>";
}

}  // namespace

TEST(Config, DefaultsAreTheDeclaredOnes) {
  const auto r = make_registry();
  const Config c(r);
  EXPECT_EQ(c.real("ring.R"), 30.0);
  EXPECT_EQ(c.real("ring.thickness"), 0.1);
  EXPECT_EQ(c.string("lattice.type"), "vectorizable");
  EXPECT_EQ(c.integer("lattice.seed"), 1);
  const auto p = MeshParameters::from_config(c);
  EXPECT_EQ(p.outer_radius, 30.0);
  EXPECT_EQ(p.min_area, 0.1);
  EXPECT_EQ(p.sliver_rule, SliverRule::drop);
  Config merged(r);
  merged.set_from_string("mesh.sliver_rule", "merge");
  EXPECT_EQ(MeshParameters::from_config(merged).sliver_rule, SliverRule::merge);
}

TEST(Config, FileThenOverridesInOrder) {
  const auto r = make_registry();
  const std::string file =
      write_temp("[ring]\nR = 40\nthickness = 0.25\n[lattice]\ntype = \"poisson\"\n");
  const Config c =
      load_config(r, file, {"ring.R=50.5", "test.rates=[0.5, 1, 2]", "test.flag=true"});
  EXPECT_EQ(c.real("ring.R"), 50.5);  // override wins over the file
  EXPECT_EQ(c.real("ring.thickness"), 0.25);
  EXPECT_EQ(c.string("lattice.type"), "poisson");
  EXPECT_EQ(c.real_list("test.rates"), (std::vector<double>{0.5, 1.0, 2.0}));
  EXPECT_TRUE(c.boolean("test.flag"));
  std::remove(file.c_str());
}

TEST(Config, ResolvedTomlReadsBackToTheSameValues) {
  const auto r = make_registry();
  const Config c =
      load_config(r, std::nullopt,
                  {"ring.R=33.3333333333333", "lattice.seed=987654321", "test.rates=0.125,3e-5"});
  const std::string file = write_temp(c.to_toml(true));
  const Config back = load_config(r, file, {});
  EXPECT_EQ(back.to_toml(false), c.to_toml(false));
  EXPECT_EQ(back.real("ring.R"), 33.3333333333333);  // shortest round-trip formatting
  std::remove(file.c_str());
}

TEST(Config, EveryBadInputNamesItsKey) {
  const auto r = make_registry();
  EXPECT_EQ(error_key(r, std::nullopt, {"ring.radius=3"}), "ring.radius");        // unknown key
  EXPECT_EQ(error_key(r, std::nullopt, {"ring.R=abc"}), "ring.R");                // wrong type
  EXPECT_EQ(error_key(r, std::nullopt, {"ring.thickness=0"}), "ring.thickness");  // open bound
  EXPECT_EQ(error_key(r, std::nullopt, {"ring.thickness=1.0001"}), "ring.thickness");
  EXPECT_EQ(error_key(r, std::nullopt, {"lattice.seed=1.5"}), "lattice.seed");  // not integral
  EXPECT_EQ(error_key(r, std::nullopt, {"lattice.type=hexagonal"}),
            "lattice.type");  // not a choice
  EXPECT_EQ(error_key(r, std::nullopt, {"test.flag=yes"}), "test.flag");
  EXPECT_EQ(error_key(r, std::nullopt, {"test.rates=[0.1, -1]"}), "test.rates");
  EXPECT_EQ(error_key(r, std::nullopt, {"ring.R"}), "ring.R");  // no '='
  EXPECT_EQ(error_key(r, std::string("/nonexistent/ringfrag.toml"), {}),
            "/nonexistent/ringfrag.toml");
  const std::string wrong_type = write_temp("[ring]\nR = \"big\"\n");
  EXPECT_EQ(error_key(r, wrong_type, {}), "ring.R");
  const std::string unknown = write_temp("[rnig]\nR = 3\n");
  EXPECT_EQ(error_key(r, unknown, {}), "rnig.R");
  const std::string broken = write_temp("[ring\nR = 3\n");
  EXPECT_EQ(error_key(r, broken, {}), broken);
  for (const auto& f : {wrong_type, unknown, broken}) std::remove(f.c_str());
}

// Before: run.t_min = 50 with run.t_max = 10 was accepted (the floor never acts). A rule between
// keys is checked at load, naming the key; the default floor under a short run.t_max is no
// mistake (the run just ends at run.t_max).
TEST(Config, ACrossKeyRuleIsCheckedAtLoadNamingTheKey) {
  ParameterRegistry r;
  declare_run_parameters(r);
  EXPECT_EQ(error_key(r, std::nullopt, {"run.t_min=50", "run.t_max=10"}), "run.t_min");
  try {
    (void)load_config(r, std::nullopt, {"run.t_max=10", "run.t_min=50"});
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("is after run.t_max = 10"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW((void)load_config(r, std::nullopt, {"run.t_max=2"}));
  EXPECT_NO_THROW((void)load_config(r, std::nullopt, {"run.t_min=5", "run.t_max=10"}));
}

// Before: a 100 000-character value was echoed whole in the message.
TEST(Config, ALongBadValueIsQuotedByItsBeginningAndLength) {
  const auto r = make_registry();
  const std::string value(100000, '7');
  try {
    (void)load_config(r, std::nullopt, {"ring.R=x" + value});
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.key(), "ring.R");
    EXPECT_LT(what.size(), 200U) << what.substr(0, 300);
    EXPECT_NE(what.find("(100001 characters)"), std::string::npos) << what.substr(0, 300);
  }
}

TEST(Config, ErrorMessageIsOneLineWithTheReason) {
  const auto r = make_registry();
  try {
    load_config(r, std::nullopt, {"ring.thickness=2"});
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos);
    EXPECT_NE(what.find("ring.thickness"), std::string::npos);
    EXPECT_NE(what.find("(0, 1]"), std::string::npos) << what;
  }
}

// The documented ranges read at a glance: material scales used to print as
// [0.0, 1000000000000.0].
TEST(Config, RangesPrintTheirBoundsShort) {
  EXPECT_EQ(material_scale().describe(), "[1e-12, 1e12]");
  EXPECT_EQ(material_scale(true).describe(), "[0, 1e12]");
  EXPECT_EQ(normalised_rate_range().describe(), "[1e-9, 1000]");
  EXPECT_EQ((Range{0.0, 1.0, true, false}.describe()), "(0, 1]");
  EXPECT_EQ((Range{0.25, {}, false, true}.describe()), "[0.25, inf)");
  EXPECT_EQ((Range{{}, 2.5e-7, false, false}.describe()), "(-inf, 2.5e-7]");
}

// A number a double cannot hold is named as such (it used to be "expected a number" for
// 5e-324, and 1e400 the same), and what is no number still is.
TEST(Config, ANumberBeyondADoubleIsSaidToBeOne) {
  const auto r = make_registry();
  const auto message = [&](const std::string& value) {
    try {
      (void)load_config(r, std::nullopt, {"ring.R=" + value});
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), "ring.R");
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("5e-324").find("below the smallest normal double"), std::string::npos);
  EXPECT_NE(message("1e400").find("beyond the range of a double"), std::string::npos);
  EXPECT_NE(message("-1e400").find("beyond the range of a double"), std::string::npos);
  EXPECT_NE(message("inf").find("expected a finite number"), std::string::npos);
  EXPECT_NE(message("abc").find("expected a number, got \"abc\""), std::string::npos);
}

// --- open tables (keys the user names, e.g. compare.arms) ----------------------------------------

TEST(Config, OpenTableKeepsEntriesInOrderAsTomlText) {
  auto r = make_registry();
  r.declare_open_table("test.arms", "arms of a test");
  const std::string file = write_temp(
      "[test.arms.b]\nmethod = \"dem\"\n[test.arms.b.set]\n\"ring.R\" = 12\n\"test.rates\" = "
      "[0.5, 2.0]\n[test.arms.a]\nmethod = \"fem\"\n");
  // --set after the file: a bare word becomes a string, a number stays one; a key given again
  // keeps its place and takes the later value.
  const Config c = load_config(
      r, file, {"test.arms.b.set.ring.R=14", "test.arms.c.method=dem", "test.arms.c.flag=true"});
  const std::vector<OpenTableEntry> entries = c.open_table("test.arms");
  ASSERT_EQ(entries.size(), 6u);
  EXPECT_EQ(entries[0].key, "b.method");
  EXPECT_EQ(entries[0].text, "\"dem\"");
  EXPECT_EQ(entries[1].key, "b.set.ring.R");
  EXPECT_EQ(entries[1].text, "14");
  EXPECT_EQ(entries[2].text, "[0.5, 2.0]");
  EXPECT_EQ(entries[3].key, "a.method");
  EXPECT_EQ(entries[4].key, "c.method");
  EXPECT_EQ(entries[4].text, "\"dem\"");
  EXPECT_EQ(entries[5].text, "true");
  // Not parameters: the declared ones are untouched, and the table is written back by to_toml.
  EXPECT_EQ(c.real("ring.R"), 30.0);
  const std::string resolved = write_temp(c.to_toml(true));
  const Config back = load_config(r, resolved, {});
  const std::vector<OpenTableEntry> again = back.open_table("test.arms");
  ASSERT_EQ(again.size(), entries.size());
  for (std::size_t k = 0; k < entries.size(); ++k) {
    EXPECT_EQ(again[k].key, entries[k].key);
    EXPECT_EQ(again[k].text, entries[k].text);
  }
  // A key beside the table is still checked.
  EXPECT_EQ(error_key(r, std::nullopt, {"test.armsx.a=1"}), "test.armsx.a");
  EXPECT_THROW(c.open_table("test.nothing"), std::logic_error);
  Config cleared = c;
  cleared.clear_open_table("test.arms");
  EXPECT_TRUE(cleared.open_table("test.arms").empty());
  EXPECT_EQ(c.open_table("test.arms").size(), 6u);
  for (const auto& f : {file, resolved}) std::remove(f.c_str());
}

TEST(Config, NoParameterInsideAnOpenTable) {
  ParameterRegistry r;
  r.declare_real("test.arms.x", 1.0, "1", "a parameter where the table goes");
  EXPECT_THROW(r.declare_open_table("test.arms", "arms"), std::logic_error);
  ParameterRegistry s;
  s.declare_open_table("test.arms", "arms");
  EXPECT_THROW(s.declare_real("test.arms.x", 1.0, "1", "inside the table"), std::logic_error);
  EXPECT_THROW(s.declare_open_table("test.arms", "again"), std::logic_error);
}

// A mistyped key gets the key it is a typo of, or the keys of its table (there was no
// suggestion for ring.raduis).
TEST(Config, AnUnknownKeyIsAnsweredWithTheKeysItMayMean) {
  const auto r = make_registry();
  const auto hint = [&](const std::string& key) {
    try {
      (void)load_config(r, std::nullopt, {key + "=3"});
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      const auto at = what.find("did you mean ");
      return at == std::string::npos ? std::string() : what.substr(at + 13);
    }
    return std::string("accepted");
  };
  EXPECT_EQ(hint("lattice.sed"), "lattice.seed?)");              // a typo of the whole key
  EXPECT_EQ(hint("ring.raduis"), "ring.R or ring.thickness?)");  // the keys of its table
  EXPECT_EQ(hint("mesh.min_aera"), "mesh.min_area?)");
  EXPECT_EQ(hint("zz"), "");  // nothing near: no guess
}

TEST(Suggestion, TheClosestNameIsATypoAwayAndUnique) {
  EXPECT_EQ(edit_distance("dme", "dem"), 1U);  // a swap of two neighbours is one edit
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3U);
  EXPECT_EQ(closest_name("dme", {"mesh", "dem", "fem"}), "dem");
  EXPECT_EQ(closest_name("--outt", {"--out", "--set", "--restart"}), "--out");
  EXPECT_EQ(closest_name("frobnicate", {"mesh", "dem", "fem"}), "");
  EXPECT_EQ(closest_name("xem", {"dem", "fem"}), "");  // two equally close: no guess
}
