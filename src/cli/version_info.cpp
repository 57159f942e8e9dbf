// `pebbledem info`: version, build and threads, for bug reports and summary.json provenance.
#include <omp.h>

#include <iostream>

#include "cli/command_registry.h"

namespace pebbledem::cli {
namespace {
const CommandRegistration version_info_registration{{"info", 100,
                                        [](CLI::App&) -> std::function<int()> {
                                          return [] {
                                            std::cout << "pebbledem " << PEBBLEDEM_VERSION << "\n"
                                                      << "compiler: " << __VERSION__ << "\n"
                                                      << "openmp threads: " << omp_get_max_threads() << "\n";
                                            return 0;
                                          };
                                        },
                                        "Print version, compiler and thread count"}};
}  // namespace
}  // namespace pebbledem::cli
