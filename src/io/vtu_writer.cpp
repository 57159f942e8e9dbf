#include "io/vtu_writer.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ostream>
#include <stdexcept>

#include "io/atomic_file.h"

namespace pebbledem::io {
namespace {

// Streams bytes out as base64 without holding a whole array: a 50-million-pebble snapshot needs no
// gigabyte-sized buffer.
class Base64Writer {
 public:
  explicit Base64Writer(std::ostream& out) : out_(out) { text_.reserve(kFlushBytes + 4); }

  void put(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      pending_[pending_size_++] = bytes[i];
      if (pending_size_ == 3) {
        encode(3);
        pending_size_ = 0;
      }
    }
    if (text_.size() >= kFlushBytes) flush();
  }

  // Pads the last group and writes everything out.
  void finish() {
    if (pending_size_ > 0) {
      std::fill(pending_.begin() + static_cast<std::ptrdiff_t>(pending_size_), pending_.end(), 0);
      encode(pending_size_);
      pending_size_ = 0;
    }
    flush();
  }

 private:
  static constexpr std::size_t kFlushBytes = std::size_t{1} << 16;
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

  void encode(std::size_t n) {
    const unsigned v = (static_cast<unsigned>(pending_[0]) << 16) | (static_cast<unsigned>(pending_[1]) << 8) |
                       static_cast<unsigned>(pending_[2]);
    text_.push_back(kAlphabet[(v >> 18) & 63]);
    text_.push_back(kAlphabet[(v >> 12) & 63]);
    text_.push_back(n > 1 ? kAlphabet[(v >> 6) & 63] : '=');
    text_.push_back(n > 2 ? kAlphabet[v & 63] : '=');
  }

  void flush() {
    out_.write(text_.data(), static_cast<std::streamsize>(text_.size()));
    text_.clear();
  }

  std::ostream& out_;
  std::array<unsigned char, 3> pending_{};
  std::size_t pending_size_ = 0;
  std::string text_;
};

template <class T>
constexpr const char* vtk_type() {
  if constexpr (std::is_same_v<T, double>) return "Float64";
  if constexpr (std::is_same_v<T, std::uint32_t>) return "UInt32";
  if constexpr (std::is_same_v<T, std::int64_t>) return "Int64";
  if constexpr (std::is_same_v<T, std::uint8_t>) return "UInt8";
}

template <class T>
void append_ascii(std::string& text, T value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest round trip
  if (ec == std::errc()) text.append(std::string_view(buffer, static_cast<std::size_t>(end - buffer)));
}

// One DataArray of n tuples of `components` values; value(i, c) gives component c of tuple i.
template <class T, class Value>
void write_array(std::ostream& out, VtuEncoding encoding, std::string_view name, std::size_t components,
                 std::size_t n, Value value) {
  out << "        <DataArray type=\"" << vtk_type<T>() << "\" Name=\"" << name << "\"";
  if (components > 1) out << " NumberOfComponents=\"" << components << "\"";
  out << " format=\"" << (encoding == VtuEncoding::binary ? "binary" : "ascii") << "\">\n          ";
  if (encoding == VtuEncoding::binary) {
    // Inline binary: base64 of a UInt64 byte count followed by the raw values, as one stream.
    Base64Writer base64(out);
    const std::uint64_t bytes = static_cast<std::uint64_t>(n) * components * sizeof(T);
    base64.put(&bytes, sizeof bytes);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < components; ++c) {
        const T v = value(i, c);
        base64.put(&v, sizeof v);
      }
    base64.finish();
  } else {
    std::string text;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < components; ++c) {
        if constexpr (std::is_same_v<T, std::uint8_t>) {
          append_ascii(text, static_cast<unsigned>(value(i, c)));
        } else {
          append_ascii(text, value(i, c));
        }
        text.push_back(' ');
      }
      if (text.size() > (std::size_t{1} << 16)) {
        out << text << "\n          ";
        text.clear();
      }
    }
    out << text;
  }
  out << "\n        </DataArray>\n";
}

bool valid_name(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
           c == '-' || c == '+';
  });
}

void check_fields(const dem::ParticleStore& store, const std::vector<NamedField>& fields) {
  std::vector<std::string> names{"radius_m", "id", "velocity_m_s", "angular_velocity_rad_s", "force_N"};
  for (const auto& field : fields) {
    if (!valid_name(field.name))
      throw std::invalid_argument(fmt::format("vtu field name '{}' is empty or not [A-Za-z0-9_.+-]", field.name));
    if (std::find(names.begin(), names.end(), field.name) != names.end())
      throw std::invalid_argument(fmt::format("vtu field name '{}' is used twice", field.name));
    names.push_back(field.name);
    if (field.values.size() != store.size())
      throw std::invalid_argument(fmt::format("vtu field '{}' has {} values for {} pebbles", field.name,
                                              field.values.size(), store.size()));
  }
  const std::size_t n = store.size();
  for (const auto* v : {&store.x, &store.y, &store.z, &store.radius, &store.vx, &store.vy, &store.vz, &store.wx,
                        &store.wy, &store.wz, &store.fx, &store.fy, &store.fz})
    if (v->size() < n) throw std::invalid_argument("write_particles_vtu: particle store arrays shorter than its size");
}

const char* byte_order() { return std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian"; }

std::string xml_attribute(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out.push_back(static_cast<unsigned char>(c) < 0x20 ? ' ' : c);
    }
  }
  return out;
}

}  // namespace

void write_particles_vtu(const std::filesystem::path& path, const dem::ParticleStore& store,
                         const std::vector<NamedField>& extra_fields, VtuEncoding encoding) {
  check_fields(store, extra_fields);
  const std::size_t n = store.size();
  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"" << byte_order()
      << "\" header_type=\"UInt64\">\n"
      << "  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n"
      << "      <PointData Scalars=\"radius_m\" Vectors=\"velocity_m_s\">\n";
  const auto vec3 = [](const std::vector<double>& a, const std::vector<double>& b, const std::vector<double>& c) {
    return [&a, &b, &c](std::size_t i, std::size_t k) { return k == 0 ? a[i] : (k == 1 ? b[i] : c[i]); };
  };
  write_array<double>(out, encoding, "radius_m", 1, n, [&](std::size_t i, std::size_t) { return store.radius[i]; });
  write_array<std::uint32_t>(out, encoding, "id", 1, n, [&](std::size_t i, std::size_t) { return store.id[i]; });
  write_array<double>(out, encoding, "velocity_m_s", 3, n, vec3(store.vx, store.vy, store.vz));
  write_array<double>(out, encoding, "angular_velocity_rad_s", 3, n, vec3(store.wx, store.wy, store.wz));
  write_array<double>(out, encoding, "force_N", 3, n, vec3(store.fx, store.fy, store.fz));
  for (const auto& field : extra_fields)
    write_array<double>(out, encoding, field.name, 1, n, [&](std::size_t i, std::size_t) { return field.values[i]; });
  out << "      </PointData>\n"
      << "      <Points>\n";
  write_array<double>(out, encoding, "position_m", 3, n, vec3(store.x, store.y, store.z));
  out << "      </Points>\n"
      << "      <Cells>\n";
  // One VTK_VERTEX (type 1) per pebble: cell i holds point i.
  write_array<std::int64_t>(out, encoding, "connectivity", 1, n,
                            [](std::size_t i, std::size_t) { return static_cast<std::int64_t>(i); });
  write_array<std::int64_t>(out, encoding, "offsets", 1, n,
                            [](std::size_t i, std::size_t) { return static_cast<std::int64_t>(i + 1); });
  write_array<std::uint8_t>(out, encoding, "types", 1, n, [](std::size_t, std::size_t) { return std::uint8_t{1}; });
  out << "      </Cells>\n"
      << "    </Piece>\n"
      << "  </UnstructuredGrid>\n"
      << "</VTKFile>\n";
  file.commit();
}

void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries) {
  for (const auto& entry : entries)
    if (!std::isfinite(entry.time_s)) throw std::invalid_argument(fmt::format("write_pvd: non-finite time for {}", entry.file));
  std::string text = fmt::format(
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"{}\">\n  <Collection>\n",
      byte_order());
  for (const auto& entry : entries) {
    text += "    <DataSet timestep=\"";
    append_ascii(text, entry.time_s);
    text += fmt::format("\" group=\"\" part=\"0\" file=\"{}\"/>\n", xml_attribute(entry.file));
  }
  text += "  </Collection>\n</VTKFile>\n";
  write_file_atomically(path, text);
}

}  // namespace pebbledem::io
