#pragma once
// Reading crush tests: a long-format CSV (pebble,diameter_mm,travel_mm,force_N; the unit is read
// from each column name), a Zwick testXpert .TXT export, or a folder of either (one file per
// pebble, read in natural order, subfolders not entered).
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "crushtest/crush_curve.h"

namespace pebbledem::crushtest {

struct CurveInput {
  std::vector<LoadedCurve> pebbles;
  std::vector<std::string> notes;  // e.g. subfolders that were not read
};

// Reads a file or a folder. Throws InputError when nothing can be read at all (no such path, an
// empty folder, or a single file with a structural fault such as a missing column). Problems that
// concern one pebble (a bad cell, a zero diameter) are returned in its LoadedCurve.
CurveInput read_crush_input(const std::filesystem::path& path);

// The readers behind it, on text already loaded (source names the file in messages).
// A file holding a long-format table, possibly several pebbles. default_pebble names the pebble
// when the table has no pebble column.
std::vector<LoadedCurve> parse_long_format(std::string_view text, const std::string& source,
                                           const std::string& default_pebble);
// One Zwick export: header lines "key",value,"unit", a column-name line, a unit line, then data.
LoadedCurve parse_zwick_export(std::string_view text, const std::string& source, const std::string& pebble);

// True if the text's first non-empty line looks like a long-format header (used to tell the two
// formats apart by content, whatever the file extension).
bool looks_like_long_format(std::string_view text);

// Natural ordering of file names: "p2" before "p10".
bool natural_less(const std::string& a, const std::string& b);

}  // namespace pebbledem::crushtest
