#pragma once
// Study files (TOML): a [study] table of options, a [paper] table of the paper's reference numbers,
// and one [[bed]] per bed naming its run config (relative to the study file). Every bed config is
// read and validated here, so that a bad study fails before any simulation time is spent.
#include <filesystem>

#include "scenario/study.h"

namespace pebbledem::io {

scenario::StudyConfig read_study(const std::filesystem::path& path);

}  // namespace pebbledem::io
