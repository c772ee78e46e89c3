// SPDX-License-Identifier: GPL-3.0-or-later
// The one line a command's failure is reported with, by its type; its status is exit_status's.
#include <iostream>
#include <new>

#include "app.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/interruption.hpp"
#include "ringfrag/common/suggestion.hpp"

namespace ringfrag::app {

namespace {

/// The line for `failure`, empty where it has been said already.
std::string failure_line(const std::exception_ptr& failure) {
  try {
    std::rethrow_exception(failure);
  } catch (const ExitStatus&) {
    return "";  // the command has printed what there was to say
  } catch (const FailedOnAnotherRank&) {
    return "";  // rank 0 has said why
  } catch (const RunInterrupted& e) {
    // Agreed by every rank (the stop is combined, the input is the same): said once, on a line
    // of its own after any progress line.
    return world_rank() == 0 ? "\nringfrag: " + std::string(e.what()) : "";
  } catch (const ConfigError& e) {
    return world_rank() == 0 ? "ringfrag: error: " + std::string(e.what()) : "";
  } catch (const std::bad_alloc&) {
    return "ringfrag: failed: out of memory" + rank_suffix() +
           " (the mesh or the run does not fit this machine's memory or memory limit; use a "
           "smaller ring.R or mesh, or more ranks)";
  } catch (const std::exception& e) {
    return "ringfrag: failed" + rank_suffix() + ": " + e.what();
  } catch (...) {
    return "ringfrag: failed" + rank_suffix() + ": an exception of unknown type";
  }
}

}  // namespace

std::string option_hint(const CLI::App& app) {
  const CLI::App* command = &app;
  for (const CLI::App* sub : app.get_subcommands())
    if (sub->parsed()) command = sub;
  std::vector<std::string> names;
  for (const CLI::Option* option : command->get_options())
    for (const std::string& name : option->get_lnames()) names.push_back("--" + name);
  for (const std::string& extra : command->remaining()) {
    if (extra.rfind("--", 0) != 0) continue;
    const std::string word = extra.substr(0, extra.find('='));
    const std::string hint = closest_name(word, names);
    if (!hint.empty()) return " (did you mean " + hint + "?)";
  }
  return "";
}

int report_failure(const std::exception_ptr& failure) {
  const std::string line = failure_line(failure);
  if (!line.empty()) std::cerr << line << "\n";
  const int status = exit_status(failure);
  if (status == 130) interruption_reported();
  return status;
}

}  // namespace ringfrag::app
