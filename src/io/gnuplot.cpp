#include "io/gnuplot.h"

#include <cstdio>
#include <iostream>

#include "io/atomic_file.h"

namespace pebbledem::io {
namespace fs = std::filesystem;

std::string gnuplot_data_block(const std::string& name, const std::string& rows) {
  return "$" + name + " << EOD\n" + rows + (rows.empty() || rows.back() == '\n' ? "" : "\n") + "EOD\n";
}

bool render_png(const fs::path& png, const std::string& script, int width, int height) {
  fs::path temp_png = png;
  temp_png += ".tmp.png";
  const std::string full = "set terminal pngcairo noenhanced size " + std::to_string(width) + "," + std::to_string(height) +
                           " font 'Sans,11'\nset output '" + temp_png.string() + "'\n" + script + "\nunset output\n";
  fs::path script_path = png;
  script_path += ".gp";
  write_file_atomically(script_path, full);
  const std::string command = "gnuplot '" + script_path.string() + "' 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string messages;
  if (pipe) {
    char buffer[512];
    while (std::fgets(buffer, sizeof buffer, pipe)) messages += buffer;
  }
  const int status = pipe ? ::pclose(pipe) : -1;
  std::error_code ec;
  if (status != 0 || !fs::exists(temp_png, ec)) {
    fs::remove(temp_png, ec);
    std::cerr << "warning: could not render " << png.string() << " (is gnuplot installed?)"
              << (messages.empty() ? "" : ": " + messages.substr(0, messages.find('\n'))) << "\n";
    return false;
  }
  fs::rename(temp_png, png, ec);
  return !ec;
}

}  // namespace pebbledem::io
