#pragma once
// A study bed's cycle split between thread ranks (scenario::SplitBedRunner): the study's last beds
// of an uneven round get the cores as ranks with their own sub-domains instead of as OpenMP
// threads sharing one bed's arrays (docs/performance.md, "Two cores: thread ranks").
#include "scenario/study.h"

namespace pebbledem::cli {

scenario::SplitBedRunner split_study_bed_runner(bool quiet);

}  // namespace pebbledem::cli
