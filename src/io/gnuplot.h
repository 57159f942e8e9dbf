#pragma once
// Plots as PNG through gnuplot (Debian's gnuplot-nox). The script carries its data inline
// ($name << EOD blocks), so a plot is one self-contained text that is also kept beside the PNG.
#include <filesystem>
#include <string>

namespace pebbledem::io {

// Inline data block for a gnuplot script: "$name << EOD\n<rows>\nEOD\n".
std::string gnuplot_data_block(const std::string& name, const std::string& rows);

// Renders `script` (without the terminal/output lines) to `png` at width x height pixels, writing
// to a temporary file and renaming when gnuplot succeeds. Also writes the script as `<png>.gp`.
// Returns false (after a warning on stderr) if gnuplot is missing or fails; results stay usable.
bool render_png(const std::filesystem::path& png, const std::string& script, int width = 1000, int height = 700);

}  // namespace pebbledem::io
