// SPDX-License-Identifier: GPL-3.0-or-later
// "Did you mean …?" for a mistyped name (a parameter key, a sub-command, an option): the closest
// of the known names by edit distance. Written here (a dozen lines): no Debian library offers it
// on its own.
#pragma once

#include <string>
#include <vector>

namespace ringfrag {

/// Edits that turn `a` into `b`: insertions, deletions, substitutions and swaps of two
/// neighbouring characters, one each (the optimal string alignment distance).
std::size_t edit_distance(const std::string& a, const std::string& b);

/// The known name closest to `word`, if it is close enough to be a typo of it (at most 1 edit
/// for names up to 4 characters, 2 up to 9, 3 beyond); empty if none is, or if two are equally
/// close.
std::string closest_name(const std::string& word, const std::vector<std::string>& known);

}  // namespace ringfrag
