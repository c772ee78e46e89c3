// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag fem` on 1 and 2 MPI ranks: the same fragments — and, since every node force is
// summed in the same order on any number of ranks, bit-identical final states.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ringfrag/common/directory_lock.hpp"
#include "ringfrag/common/hdf5_file.hpp"
#include "support/ringfrag_cli.hpp"

using namespace ringfrag;
using ringfrag::testing::scratch_dir;

namespace {

// A small ring, fast enough to fragment (segments and some non-spanning pieces).
const std::string kCase =
    " --set ring.R=16 --set ring.thickness=0.2 --set load.strain_rate=0.05 --set run.snapshots=2";

int mpirun(int ranks, const std::string& args) {
  const std::string command = "mpirun --oversubscribe --allow-run-as-root -np " +
                              std::to_string(ranks) + " " + std::string(RINGFRAG_BINARY) + " " +
                              args + " > /dev/null 2>&1";
  const int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(FemMpi, OneAndTwoRanksGiveTheSameFragments) {
  const std::string one = scratch_dir("fem_mpi", "one"), two = scratch_dir("fem_mpi", "two");
  ASSERT_EQ(mpirun(1, "fem" + kCase + " --out " + one), 0);
  ASSERT_EQ(mpirun(2, "fem" + kCase + " --out " + two), 0);
  const nlohmann::json s1 = read_json(one + "/summary.json"), s2 = read_json(two + "/summary.json");
  EXPECT_EQ(s1["ranks"], 1);
  EXPECT_EQ(s2["ranks"], 2);
  EXPECT_GT(s1["n_links_broken"].get<int>(), 0);
  EXPECT_EQ(s1["fragments"], s2["fragments"]);
  EXPECT_EQ(s1["n_links_broken"], s2["n_links_broken"]);
  EXPECT_EQ(s1["n_steps"], s2["n_steps"]);
  const Hdf5File a(one + "/run.h5", Hdf5File::Mode::read), b(two + "/run.h5", Hdf5File::Mode::read);
  EXPECT_EQ(a.read_integers("/fragments/cell_fragment"),
            b.read_integers("/fragments/cell_fragment"));
  EXPECT_EQ(a.read_integers("/final/link_intact"), b.read_integers("/final/link_intact"));
  // Bit-identical trajectories (the energies are MPI sums and may differ in the last bits).
  EXPECT_EQ(a.read_doubles("/final/node_displacement"), b.read_doubles("/final/node_displacement"));
  EXPECT_EQ(a.read_doubles("/final/node_velocity"), b.read_doubles("/final/node_velocity"));
  EXPECT_EQ(a.read_doubles("/final/damage"), b.read_doubles("/final/damage"));
  std::printf("fem on 1 and 2 ranks: %d fragments, %d links broken, identical final states\n",
              s1["fragments"]["total"].get<int>(), s1["n_links_broken"].get<int>());
  std::filesystem::remove_all(one);
  std::filesystem::remove_all(two);
}

TEST(FemCli, BadInputIsOneLineNamingTheParameter) {
  const auto r = ringfrag::testing::run_ringfrag_captured("fem --set cohesive.G_c=1e-9 --out " +
                                                          scratch_dir("fem_cli", "bad"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("cohesive.G_c"), std::string::npos) << r.output;
  EXPECT_EQ(ringfrag::testing::run_ringfrag(
                "fem --set fem.elements_per_edge=0 --out /tmp/ringfrag_fem_cli_x"),
            2);
  EXPECT_EQ(ringfrag::testing::run_ringfrag(
                "fem --set fem.poisson_ratio=0.7 --out /tmp/ringfrag_fem_cli_x"),
            2);
}

// Before: under mpirun, rank 0 refusing --out (held by another process) left rank 1 waiting in
// the calibration's collective calls. Every rank learns of the refusal: status 2, one line.
TEST(FemCli, ARefusedDirectoryEndsEveryRank) {
  const std::string dir = scratch_dir("fem_cli", "held");
  std::filesystem::create_directories(dir);
  const DirectoryLock held(dir, "a test's files");
  const auto r = ringfrag::testing::run_captured(
      "timeout 120 mpirun --oversubscribe --allow-run-as-root -np 2 " +
      std::string(RINGFRAG_BINARY) + " fem" + kCase + " --out " + dir);
  EXPECT_NE(r.output.find("--out: " + dir + " is in use"), std::string::npos) << r.output;
  EXPECT_NE(r.status, 124) << "a rank was left waiting\n" << r.output;
  EXPECT_NE(r.status, 0) << r.output;
  std::size_t lines = 0;
  for (std::size_t at = r.output.find("is in use"); at != std::string::npos;
       at = r.output.find("is in use", at + 1))
    ++lines;
  EXPECT_EQ(lines, 1U) << "said once, by rank 0\n" << r.output;
  std::filesystem::remove_all(dir);
}

// A campaign of FEM runs (sweep.method = fem): each run on MPI_COMM_SELF, spread over two
// threads or over two MPI ranks — the same results either way.
TEST(FemSweep, ThreadsAndMpiRanksGiveTheSameCampaign) {
  const std::string grid =
      " --set sweep.method=fem --set ring.R=12 --set 'sweep.thicknesses=[0.3]'"
      " --set 'sweep.strain_rates=[0.003,0.03,0.3]' --set sweep.realizations=2";
  const std::string threads = scratch_dir("fem_sweep", "threads"),
                    ranks = scratch_dir("fem_sweep", "ranks");
  ASSERT_EQ(
      ringfrag::testing::run_ringfrag("sweep" + grid + " --set sweep.workers=2 --out " + threads),
      0);
  ASSERT_EQ(mpirun(2, "sweep" + grid + " --out " + ranks), 0);
  nlohmann::json a = read_json(threads + "/summary.json"), b = read_json(ranks + "/summary.json");
  EXPECT_EQ(a["method"], "fem");
  EXPECT_EQ(a["n_runs_finished"], 6);
  a.erase("provenance");  // the date and host of the writing
  b.erase("provenance");
  EXPECT_EQ(a, b);
  // The store's links-broken column holds the FEM's broken links, run by run as in the runs'
  // summaries (it was all zeros while the store read the DEM's key), and the rings do break.
  const Hdf5File store(threads + "/store.h5", Hdf5File::Mode::read);
  const std::vector<std::int64_t> broken = store.read_integers("/runs/n_links_broken");
  const nlohmann::json summaries = nlohmann::json::parse(store.read_text("/runs/summaries"));
  ASSERT_EQ(broken.size(), 6u);
  ASSERT_EQ(summaries.size(), 6u);
  for (std::size_t k = 0; k < broken.size(); ++k)
    EXPECT_EQ(broken[k], summaries[k]["n_links_broken"].get<std::int64_t>());
  EXPECT_GT(*std::max_element(broken.begin(), broken.end()), 0);
  std::filesystem::remove_all(threads);
  std::filesystem::remove_all(ranks);
}
