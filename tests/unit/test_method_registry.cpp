// SPDX-License-Identifier: GPL-3.0-or-later
// The method registry: a variant of a method, defined and registered here in the test (the DEM
// with contacts off, under another name), runs a two-point campaign through the unchanged
// campaign layer; the registry refuses a second method of the same name and names the known
// ones for an unknown one.
#include <gtest/gtest.h>

#include <filesystem>

#include "ringfrag/app/program_parameters.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/compare/campaign_store.hpp"
#include "ringfrag/compare/sweep.hpp"
#include "ringfrag/dem/dem_method.hpp"
#include "support/ringfrag_cli.hpp"

using namespace ringfrag;

namespace {

/// The toy variant: the DEM's parameters and campaign preparation, its run with contact.enabled
/// forced off, reported under its own name.
Method dem_without_contacts() {
  Method base = dem::dem_method();
  Method variant = base;
  variant.name = "dem_no_contact";
  variant.description = "the DEM with the contact law switched off";
  variant.declare_parameters = {};  // the base method declares them
  variant.run = [run = base.run](const Config& config, const RunControl& control) {
    Config c = config;
    c.set("contact.enabled", false);
    RunResult result = run(c, control);
    result.summary.method = "dem_no_contact";
    return result;
  };
  return variant;
}

}  // namespace

TEST(MethodRegistry, AVariantRegisteredInTheTestRunsACampaign) {
  MethodRegistry methods;
  methods.add(dem::dem_method());
  methods.add(dem_without_contacts());
  const ParameterRegistry parameters = ringfrag::app::program_parameters(methods);
  const Config config =
      load_config(parameters, std::nullopt,
                  {"sweep.method=dem_no_contact", "ring.R=10", "sweep.thicknesses=[0.3]",
                   "sweep.strain_rates=[0.05,2]", "sweep.realizations=1", "sweep.workers=1",
                   "run.t_max=3", "run.t_min=0"});
  const std::string dir = ringfrag::testing::scratch_dir("method_registry", "toy");
  std::filesystem::remove_all(dir);
  const compare::SweepOutcome outcome =
      compare::run_sweep(config, dir, methods, compare::SweepOptions{});
  EXPECT_EQ(outcome.runs_planned, 2u);
  EXPECT_EQ(outcome.runs_this_session, 2u);

  const auto runs = compare::read_store(dir + "/store.h5").finished;
  ASSERT_EQ(runs.size(), 2u);
  for (const auto& [id, record] : runs) {
    EXPECT_EQ(record.summary.method, "dem_no_contact");
    // Contacts off: no contact energy at any time, exactly (the law is never evaluated).
    EXPECT_EQ(record.summary.energy.contact, 0.0) << "run " << id;
    EXPECT_GT(record.summary.n_links_broken, 0u) << "run " << id;  // both rates break the ring
    EXPECT_EQ(record.summary.fragments.total, record.fragment_mass.size());
  }
  std::filesystem::remove_all(dir);
}

TEST(MethodRegistry, NamesAreUniqueAndUnknownOnesAreNamed) {
  MethodRegistry methods;
  methods.add(dem::dem_method());
  EXPECT_THROW(methods.add(dem::dem_method()), std::logic_error);
  try {
    methods.find("lattice_spring");
    FAIL() << "an unknown method was found";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "sweep.method");
    EXPECT_NE(std::string(e.what()).find("dem"), std::string::npos) << e.what();
  }
}
