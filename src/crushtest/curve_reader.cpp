// Dispatch between the input forms: one file (long format or Zwick export, told apart by content)
// or a folder holding one file per pebble.
#include "crushtest/curve_reader.h"

#include <algorithm>
#include <cctype>

#include "common/error.h"
#include "io/table_reader.h"

namespace pebbledem::crushtest {
namespace fs = std::filesystem;
namespace {

// Crush-test files in a folder: .csv and .txt in any case.
bool is_curve_file(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".csv" || ext == ".txt";
}

// A file is a batch of its own (long format may hold many pebbles); a structural fault that
// prevents reading it at all is reported once, under the file's name.
std::vector<LoadedCurve> read_file(const fs::path& path) {
  const std::string source = path.string();
  const std::string stem = path.stem().string();
  const std::string text = io::read_text_file(path);
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) throw InputError(source + ": empty file");
  if (looks_like_long_format(text)) return parse_long_format(text, source, stem);
  return {parse_zwick_export(text, source, stem)};
}

}  // namespace

bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool digit_a = std::isdigit(static_cast<unsigned char>(a[i])), digit_b = std::isdigit(static_cast<unsigned char>(b[j]));
    if (digit_a && digit_b) {
      std::size_t i_end = i, j_end = j;
      while (i_end < a.size() && std::isdigit(static_cast<unsigned char>(a[i_end]))) ++i_end;
      while (j_end < b.size() && std::isdigit(static_cast<unsigned char>(b[j_end]))) ++j_end;
      // Compare digit runs by value: strip leading zeros, then longer is larger, then lexically.
      std::string_view run_a(a.data() + i, i_end - i), run_b(b.data() + j, j_end - j);
      run_a.remove_prefix(std::min(run_a.find_first_not_of('0'), run_a.size()));
      run_b.remove_prefix(std::min(run_b.find_first_not_of('0'), run_b.size()));
      if (run_a.size() != run_b.size()) return run_a.size() < run_b.size();
      if (run_a != run_b) return run_a < run_b;
      i = i_end;
      j = j_end;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

CurveInput read_crush_input(const fs::path& path) {
  std::error_code ec;
  CurveInput input;
  if (fs::is_regular_file(path, ec)) {
    input.pebbles = read_file(path);  // structural faults throw: nothing in the file is usable
    return input;
  }
  if (!fs::is_directory(path, ec)) throw InputError(path.string() + ": no such file or folder");

  std::vector<fs::path> files;
  std::vector<std::string> subfolders;
  for (const auto& entry : fs::directory_iterator(path, ec)) {
    if (entry.is_directory(ec)) subfolders.push_back(entry.path().filename().string());
    else if (entry.is_regular_file(ec) && is_curve_file(entry.path())) files.push_back(entry.path());
  }
  if (ec) throw InputError(path.string() + ": cannot list folder: " + ec.message());
  if (files.empty()) throw InputError(path.string() + ": folder holds no .csv or .txt crush-test files");
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return natural_less(a.filename().string(), b.filename().string());
  });
  std::sort(subfolders.begin(), subfolders.end(), natural_less);
  for (const auto& folder : subfolders) input.notes.push_back("subfolder '" + folder + "' not read (only files directly in " + path.string() + ")");

  for (const auto& file : files) {
    try {
      for (auto& pebble : read_file(file)) input.pebbles.push_back(std::move(pebble));
    } catch (const InputError& e) {
      input.pebbles.push_back({file.stem().string(), file.string(), std::nullopt, e.what()});
    }
  }
  return input;
}

}  // namespace pebbledem::crushtest
