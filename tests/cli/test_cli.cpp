// SPDX-License-Identifier: GPL-3.0-or-later
// The `ringfrag` executable as a user meets it: exit status 2 and the key named on bad input,
// the documented outputs of `ringfrag mesh`.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "ringfrag/common/hdf5_file.hpp"
#include "support/ringfrag_cli.hpp"

namespace {

using Result = ringfrag::testing::CliResult;

Result run(const std::string& args) {
  return ringfrag::testing::run_ringfrag_captured(args);
}
std::string temp_dir(const std::string& name) {
  return ringfrag::testing::scratch_dir("cli", name);
}

void expect_bad_input(const std::string& args, const std::string& key) {
  const Result r = run(args);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
  EXPECT_NE(r.output.find(key), std::string::npos) << args << "\n" << r.output;
  // One line: the error and nothing else.
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

}  // namespace

TEST(Cli, BadInputExitsWithStatusTwoNamingTheKey) {
  const std::string out = " --out " + temp_dir("bad");
  expect_bad_input("mesh --set ring.radius=3" + out, "ring.radius");
  expect_bad_input("mesh --set ring.R=abc" + out, "ring.R");
  expect_bad_input("mesh --set ring.thickness=1.5" + out, "ring.thickness");
  expect_bad_input("mesh --set lattice.type=hex" + out, "lattice.type");
  expect_bad_input("mesh --set lattice.disorder=0" + out, "lattice.disorder");
  expect_bad_input("mesh --set lattice.seed=-1" + out, "lattice.seed");
  expect_bad_input("mesh --set mesh.min_area=2" + out, "mesh.min_area");
  expect_bad_input("mesh /nonexistent/input.toml" + out, "/nonexistent/input.toml");
  const std::string directory = temp_dir("a_directory");
  std::filesystem::create_directories(directory);
  expect_bad_input("mesh " + directory + out, "is a directory");
  std::filesystem::remove_all(directory);
  expect_bad_input("frobnicate --out x", "unknown sub-command 'frobnicate'");
  // A typo of a sub-command or an option is answered with what it may mean.
  expect_bad_input("dme --out x", "unknown sub-command 'dme' (did you mean dem?");
  expect_bad_input("dem --outt x", "--outt (did you mean --out?)");
  // The defaults with a --set: refused (the --set used to be dropped without a word).
  expect_bad_input("config --defaults --set ring.R=5", "--defaults");
  expect_bad_input("mesh --set ring.thickness=0.001" + out,
                   "ring.thickness");  // impossible geometry
  const std::string file = temp_dir("bad.toml");
  std::ofstream(file) << "[ring]\nR = true\n";
  expect_bad_input("mesh " + file + out, "ring.R");
  std::filesystem::remove(file);
}

TEST(Cli, ConfigDefaultsListsEveryKeyAndReadsBack) {
  const Result r = run("config --defaults");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* key :
       {"R = 30.0", "thickness = 0.1", "type = \"vectorizable\"", "disorder = 1.0", "seed = 1",
        "min_area = 0.1", "[ring]", "[lattice]", "[mesh]"})
    EXPECT_NE(r.output.find(key), std::string::npos) << key;
  const std::string file = temp_dir("defaults.toml");
  std::ofstream(file) << r.output;
  const Result back = run("config " + file);
  EXPECT_EQ(back.status, 0) << back.output;
  std::filesystem::remove(file);
}

TEST(Cli, MeshWritesTheDocumentedOutputs) {
  const std::string dir = temp_dir("mesh");
  const Result r = run("mesh --set ring.R=20 --set ring.thickness=0.3 --out " + dir);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"mesh.h5", "mesh.xdmf", "mesh.png", "summary.json", "config.toml"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_NE(entry.path().extension(), ".tmp") << "temporary left behind";
  nlohmann::json summary;
  std::ifstream(dir + "/summary.json") >> summary;
  for (const char* key :
       {"n_cells", "n_links", "area_ring", "area_kept", "area_dropped_fraction", "wall_time_s"})
    EXPECT_TRUE(summary.contains(key)) << key;
  EXPECT_NEAR(summary["area_ring"].get<double>(), M_PI * (400.0 - 196.0), 1e-9);
  ringfrag::Hdf5File h5(dir + "/mesh.h5", ringfrag::Hdf5File::Mode::read);
  EXPECT_EQ(h5.read_doubles("/mesh/cells/area").size(), summary["n_cells"].get<std::size_t>());
  EXPECT_EQ(h5.read_doubles("/mesh/links/length").size(), summary["n_links"].get<std::size_t>());
  std::ifstream resolved(dir + "/config.toml");
  std::string text((std::istreambuf_iterator<char>(resolved)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("R = 20.0"), std::string::npos);
  EXPECT_NE(text.find("thickness = 0.3"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Cli, DemBadInputNamesTheKey) {
  const std::string out = " --out " + temp_dir("dem_bad");
  expect_bad_input("dem --set load.strain_rate=-1" + out, "load.strain_rate");
  expect_bad_input("dem --set load.profile=sideways" + out, "load.profile");
  expect_bad_input("dem --set beam.eps_th=0" + out, "beam.eps_th");
  expect_bad_input("dem --set beam.theta_th=abc" + out, "beam.theta_th");
  expect_bad_input("dem --set run.threads=-2" + out, "run.threads");
  expect_bad_input("dem --set contact.enabled=maybe" + out, "contact.enabled");
  expect_bad_input(
      "dem --set beam.threshold_distribution=uniform --set beam.threshold_spread=1.5" + out,
      "beam.threshold_spread");
  expect_bad_input("run --set run.dt_safety=2" + out, "run.dt_safety");
  // Inside the range the registry once documented, refused by the model with status 1.
  expect_bad_input("dem --set beam.threshold_spread=10" + out, "beam.threshold_spread");
  // Rates so small that the initial energy is round-off: the run used to end with status 1,
  // an "instability" at step 0 and the advice to reduce run.dt_safety.
  expect_bad_input("dem --set load.strain_rate=1e-300" + out, "load.strain_rate");
  // A number beyond a double (below its smallest normal value) is said to be one, not "expected
  // a number".
  const Result tiny = run("dem --set load.strain_rate=5e-324" + out);
  EXPECT_EQ(tiny.status, 2) << tiny.output;
  EXPECT_NE(tiny.output.find("load.strain_rate: \"5e-324\" is a number below the smallest normal "
                             "double"),
            std::string::npos)
      << tiny.output;
  // Scales of the material far beyond a double's reach used to fail inside a solver.
  expect_bad_input("dem --set material.density=1e300" + out, "material.density");
  expect_bad_input("dem --set contact.stiffness=1e300" + out, "contact.stiffness");
#ifdef RINGFRAG_HAVE_FEM
  expect_bad_input("fem --set cohesive.beta=1e300" + out, "cohesive.beta");
  expect_bad_input("fem --set cohesive.stiffness=1e300" + out, "cohesive.stiffness");
  // The cell kick is a direction of the uniform kick: under the homogeneous expansion (the
  // default) it would change nothing, so it is refused, not silently ignored.
  expect_bad_input("fem --set fem.kick=cell" + out, "fem.kick");
#endif
}

#ifdef RINGFRAG_HAVE_FEM
// A ring that cannot be meshed is refused before a calibration is spent on it: the calibration
// (minutes, then cached) used to run first and the run to be refused after it.
TEST(Cli, ARingThatCannotBeMeshedIsRefusedBeforeTheCalibration) {
  const std::string cache = temp_dir("refused_before_calibration_cache");
  std::filesystem::remove_all(cache);
  const Result r = ringfrag::testing::run_captured(
      "RINGFRAG_CACHE_DIR=" + cache + " " + std::string(RINGFRAG_BINARY) +
      " fem --set ring.R=8 --set fem.calibration=dem --out " + temp_dir("refused_before"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("ring.thickness"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(cache + "/calibration.json")) << "it calibrated first";
  std::filesystem::remove_all(cache);
}

// The same for a campaign: a thickness of sweep.thicknesses that cannot be meshed is refused,
// naming it, before the FEM arm's material is calibrated (which used to come first).
TEST(Cli, ASweepThicknessThatCannotBeMeshedIsRefusedBeforeTheCalibration) {
  const std::string cache = temp_dir("sweep_refused_before_calibration_cache");
  const std::string out = temp_dir("sweep_refused_before");
  std::filesystem::remove_all(cache);
  std::filesystem::remove_all(out);
  const Result r = ringfrag::testing::run_captured(
      "RINGFRAG_CACHE_DIR=" + cache + " " + std::string(RINGFRAG_BINARY) +
      " sweep --set sweep.method=fem --set fem.calibration=dem --set "
      "sweep.thicknesses=[0.01,0.1] --out " +
      out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("sweep.thicknesses: at 0.01"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(cache + "/calibration.json")) << "it calibrated first";
  EXPECT_FALSE(std::filesystem::exists(out)) << "a refused campaign made its directory";
  std::filesystem::remove_all(cache);
}
#endif

// A ring that cannot fit in memory is refused before it starts, naming ring.R (it used to end in
// a bare std::bad_alloc).
TEST(Cli, MeshBeyondTheMemoryLimitIsRefusedNamingTheKey) {
  const std::string out = " --out " + temp_dir("too_big");
  // Under an address-space limit of 3 GB (the program with its libraries starts in less).
  const Result r =
      ringfrag::testing::run_captured("ulimit -v 3000000; " + std::string(RINGFRAG_BINARY) +
                                      " mesh --set ring.R=5000 --set "
                                      "ring.thickness=1" +
                                      out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("ring.R"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ulimit -v"), std::string::npos) << r.output;
  // And on this machine without a limit: 102 GiB is more than its memory.
  expect_bad_input("mesh --set ring.R=5000 --set ring.thickness=1" + out, "ring.R");
}

// The cells count as well as the lattice square: a thick ring of R = 1000 under a 2 GB address
// space used to pass the check (its square alone fits), mesh for 9 s and end with status 1 and
// "out of memory"; now it is refused before any work, naming ring.R, and makes no directory.
// The thin ring of the same R fits (1.2 GB at its peak, measured) and is not refused.
TEST(Cli, AThickRingBeyondTheMemoryLimitIsRefusedBeforeAnyWork) {
  const std::string dir = temp_dir("too_thick");
  std::filesystem::remove_all(dir);
  const Result r = ringfrag::testing::run_captured(
      "ulimit -v 2000000; " + std::string(RINGFRAG_BINARY) +
      " dem --set ring.R=1000 --set ring.thickness=0.3 --out " + dir);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("ring.R: a mesh of R = 1000 l0, thickness 0.3"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("ulimit -v"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir)) << "a refused run made its directory";
}

TEST(Cli, DemWritesTheDocumentedOutputs) {
  const std::string dir = temp_dir("dem");
  const Result r =
      run("dem --set ring.R=12 --set ring.thickness=0.25 --set load.strain_rate=0.05 "
          "--set run.t_max=1.5 --set run.t_min=0 --set run.snapshots=3 --out " +
          dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("polygon-steps/s"), std::string::npos) << "timing table";
  for (const char* f : {"run.h5", "run.xdmf", "links.xdmf", "fragments.xdmf", "fragments.png",
                        "summary.json", "config.toml"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_NE(entry.path().extension(), ".tmp") << "temporary left behind";
  nlohmann::json s;
  std::ifstream(dir + "/summary.json") >> s;
  for (const char* key :
       {"n_cells", "n_links", "n_links_broken", "strain_rate", "strain_rate_normalized",
        "wave_speed", "dt", "n_steps", "t_end", "end_reason", "wall_time_s", "beam_steps_per_s",
        "polygon_steps_per_s", "fragments", "mass_fraction", "energy"})
    EXPECT_TRUE(s.contains(key)) << key;
  for (const char* key : {"total", "spanning", "bulk", "inner_surface", "outer_surface", "powder"})
    EXPECT_TRUE(s["fragments"].contains(key)) << key;
  for (const char* key :
       {"initial", "kinetic", "elastic", "contact", "dissipated", "balance_error"})
    EXPECT_TRUE(s["energy"].contains(key)) << key;
  // The raw rate is the normalised one times v_e / R.
  EXPECT_NEAR(s["strain_rate"].get<double>(), 0.05 * s["wave_speed"].get<double>() / 12.0, 1e-12);
  EXPECT_LT(s["energy"]["balance_error"].get<double>(), 0.01);
  // The fragment table in run.h5 agrees with the summary and holds all the mass.
  ringfrag::Hdf5File h5(dir + "/run.h5", ringfrag::Hdf5File::Mode::read);
  const auto masses = h5.read_doubles("/fragments/mass");
  EXPECT_EQ(masses.size(), s["fragments"]["total"].get<std::size_t>());
  double total = 0, area = 0;
  for (double m : masses) total += m;
  for (double a : h5.read_doubles("/mesh/cells/area")) area += a;
  EXPECT_NEAR(total, area, 1e-9 * area);  // ρ = 1
  EXPECT_TRUE(h5.exists("/snapshots/0002/vertices"));
  EXPECT_EQ(h5.read_doubles("/time_series/time").size(),
            h5.read_doubles("/time_series/kinetic").size());
  std::filesystem::remove_all(dir);
}

namespace {

/// Ctrl-C during a run of `method`: status 130, no run.h5 (complete or partial), no
/// summary.json and no temporary left.
void expect_interrupt_leaves_no_results(const std::string& method) {
  const std::string dir = temp_dir("interrupted_" + method);
  const pid_t child = fork();
  if (child == 0) {
    execl(RINGFRAG_BINARY, RINGFRAG_BINARY, method.c_str(), "--set", "run.t_max=1000", "--set",
          "run.t_min=1000", "--out", dir.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until the run is under way: its directory is claimed (the marker) before the set-up,
  // and the set-up of these defaults takes well under two seconds.
  for (int k = 0; k < 600 && !std::filesystem::exists(dir + "/.ringfrag"); ++k) usleep(20000);
  usleep(2000000);
  kill(child, SIGINT);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_FALSE(std::filesystem::exists(dir + "/run.h5"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/summary.json"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/config.toml"));  // a run writes only at its end
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
  std::filesystem::remove_all(dir);
}

}  // namespace

TEST(Cli, InterruptedRunLeavesNoResults) {
  expect_interrupt_leaves_no_results("dem");
}

#ifdef RINGFRAG_HAVE_FEM
TEST(Cli, InterruptedFemRunLeavesNoResults) {
  expect_interrupt_leaves_no_results("fem");
}
#endif

// An output directory that exists but may not be written is input to fix: status 2 naming --out
// (it was status 1 after the run). As root, whom permissions do not stop, the program runs without
// the capabilities that override them (setpriv drops CAP_DAC_OVERRIDE and CAP_DAC_READ_SEARCH),
// so that the directory's mode applies. Not as the user nobody: a clone in a directory only root
// may enter (mktemp -d) would leave nobody unable to start the program at all.
TEST(Cli, AnOutputDirectoryThatCannotBeWrittenIsNamed) {
  const std::string dir = temp_dir("read_only");
  std::filesystem::create_directories(dir);
  std::filesystem::permissions(
      dir, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec |
               std::filesystem::perms::group_read | std::filesystem::perms::group_exec |
               std::filesystem::perms::others_read | std::filesystem::perms::others_exec);
  const std::string as_user = geteuid() == 0 ? "setpriv --inh-caps=-dac_override,-dac_read_search "
                                               "--bounding-set=-dac_override,-dac_read_search "
                                             : "";
  const Result r = ringfrag::testing::run_captured(as_user + std::string(RINGFRAG_BINARY) +
                                                   " dem --set ring.R=8 --set ring.thickness=0.3 " +
                                                   "--out " + dir);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--out: the output directory '" + dir + "' cannot be written"),
            std::string::npos)
      << r.output;
  std::filesystem::permissions(dir, std::filesystem::perms::owner_all);
  std::filesystem::remove_all(dir);
}

// fragments.png by type (the default, with a legend) or by fragment: two different pictures of
// the same run; an unknown colouring is refused naming the key.
TEST(Cli, FragmentPictureColoursByTypeOrByFragment) {
  const std::string args =
      "dem --set ring.R=8 --set ring.thickness=0.3 --set load.strain_rate=0.1 "
      "--set run.t_max=1 --set run.t_min=0 --set run.snapshots=0";
  const std::string by_type = temp_dir("colours_type"), by_fragment = temp_dir("colours_fragment");
  ASSERT_EQ(run(args + " --out " + by_type).status, 0);
  ASSERT_EQ(run(args + " --set run.fragment_colours=fragment --out " + by_fragment).status, 0);
  const auto read = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string a = read(by_type + "/fragments.png"), b = read(by_fragment + "/fragments.png");
  ASSERT_GT(a.size(), 1000u);
  ASSERT_GT(b.size(), 1000u);
  EXPECT_NE(a, b);
  expect_bad_input(args + " --set run.fragment_colours=rainbow --out " + temp_dir("colours_bad"),
                   "run.fragment_colours");
  std::filesystem::remove_all(by_type);
  std::filesystem::remove_all(by_fragment);
}
