// SPDX-License-Identifier: GPL-3.0-or-later
// How much memory this process may use: the least of the machine's physical memory, the
// address-space and data limits (ulimit -v / -d) and the cgroup's memory.max (a container, a
// Slurm job). Used to refuse, before it starts, work that cannot fit (a mesh of R = 5000).
#pragma once

#include <cstdint>
#include <string>

namespace ringfrag {

struct MemoryLimit {
  std::uint64_t bytes = 0;  ///< usable memory; 0 if nothing could be read (no check then)
  std::string source;  ///< what set it: "physical memory", "ulimit -v", "cgroup memory.max", …
};

MemoryLimit usable_memory();

/// Throws ConfigError(key, …) when `needed_bytes` (what `what` needs, e.g. "a mesh of R = 5000 l0
/// (1.0e8 lattice points)") exceeds the usable memory.
void check_fits_in_memory(double needed_bytes, const std::string& what, const std::string& key);

}  // namespace ringfrag
