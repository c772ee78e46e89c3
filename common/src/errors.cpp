// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/errors.hpp"

namespace ringfrag {

int exit_status(const std::exception_ptr& failure) {
  try {
    std::rethrow_exception(failure);
  } catch (const ConfigError&) {
    return 2;
  } catch (const RunInterrupted&) {
    return 130;
  } catch (const FailedOnAnotherRank& e) {
    return e.status();
  } catch (const ExitStatus& e) {
    return e.status();
  } catch (...) {
    return 1;
  }
}

}  // namespace ringfrag
