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
// gigabyte-sized buffer. Bytes gather in a raw block (a multiple of 3 bytes) that is encoded a
// group at a time when full: the encoding of a byte stream does not depend on how it was cut.
class Base64Writer {
 public:
  explicit Base64Writer(std::ostream& out) : out_(out) { text_.resize(kRawBytes / 3 * 4); }

  void put(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    while (size > 0) {
      const std::size_t take = std::min(size, kRawBytes - raw_size_);
      std::memcpy(raw_.data() + raw_size_, bytes, take);
      raw_size_ += take, bytes += take, size -= take;
      if (raw_size_ == kRawBytes) encode_and_write();
    }
  }

  // Pads the last group and writes everything out.
  void finish() { encode_and_write(); }

 private:
  static constexpr std::size_t kRawBytes = 3 * (std::size_t{1} << 14);
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

  void encode_and_write() {
    const unsigned char* in = raw_.data();
    char* out = text_.data();
    std::size_t i = 0;
    for (; i + 3 <= raw_size_; i += 3, out += 4) {
      const unsigned v = (static_cast<unsigned>(in[i]) << 16) | (static_cast<unsigned>(in[i + 1]) << 8) | in[i + 2];
      out[0] = kAlphabet[(v >> 18) & 63], out[1] = kAlphabet[(v >> 12) & 63];
      out[2] = kAlphabet[(v >> 6) & 63], out[3] = kAlphabet[v & 63];
    }
    if (const std::size_t rest = raw_size_ - i; rest > 0) {  // only at the end of the stream
      const unsigned v = (static_cast<unsigned>(in[i]) << 16) | (rest > 1 ? static_cast<unsigned>(in[i + 1]) << 8 : 0u);
      out[0] = kAlphabet[(v >> 18) & 63], out[1] = kAlphabet[(v >> 12) & 63];
      out[2] = rest > 1 ? kAlphabet[(v >> 6) & 63] : '=', out[3] = '=';
      out += 4;
    }
    out_.write(text_.data(), out - text_.data());
    raw_size_ = 0;
  }

  std::ostream& out_;
  std::array<unsigned char, kRawBytes> raw_{};
  std::size_t raw_size_ = 0;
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

// The columns a snapshot file is made of, from a store or from a PebbleSnapshot.
struct Columns {
  std::size_t n = 0;
  const double *x, *y, *z, *radius, *vx, *vy, *vz, *wx, *wy, *wz, *fx, *fy, *fz;
  const std::uint32_t* id;
};

template <class Source>
Columns columns_of(const Source& s, std::size_t n) {
  return {n,         s.x.data(),  s.y.data(),  s.z.data(),  s.radius.data(), s.vx.data(), s.vy.data(), s.vz.data(),
          s.wx.data(), s.wy.data(), s.wz.data(), s.fx.data(), s.fy.data(),     s.fz.data(), s.id.data()};
}

void check_fields(std::size_t n, const std::vector<NamedField>& fields) {
  std::vector<std::string> names{"radius_m", "id", "velocity_m_s", "angular_velocity_rad_s", "force_N"};
  for (const auto& field : fields) {
    if (!valid_name(field.name))
      throw std::invalid_argument(fmt::format("vtu field name '{}' is empty or not [A-Za-z0-9_.+-]", field.name));
    if (std::find(names.begin(), names.end(), field.name) != names.end())
      throw std::invalid_argument(fmt::format("vtu field name '{}' is used twice", field.name));
    names.push_back(field.name);
    if (field.values.size() != n)
      throw std::invalid_argument(fmt::format("vtu field '{}' has {} values for {} pebbles", field.name,
                                              field.values.size(), n));
  }
}

void check_store(const dem::ParticleStore& store) {
  const std::size_t n = store.size();
  for (const auto* v : {&store.x, &store.y, &store.z, &store.radius, &store.vx, &store.vy, &store.vz, &store.wx,
                        &store.wy, &store.wz, &store.fx, &store.fy, &store.fz})
    if (v->size() < n) throw std::invalid_argument("write_particles_vtu: particle store arrays shorter than its size");
  if (store.id.size() < n) throw std::invalid_argument("write_particles_vtu: particle store arrays shorter than its size");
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

void write_columns(const std::filesystem::path& path, const Columns& c, const std::vector<NamedField>& extra_fields,
                   VtuEncoding encoding) {
  check_fields(c.n, extra_fields);
  const std::size_t n = c.n;
  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"" << byte_order()
      << "\" header_type=\"UInt64\">\n"
      << "  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n"
      << "      <PointData Scalars=\"radius_m\" Vectors=\"velocity_m_s\">\n";
  const auto vec3 = [](const double* a, const double* b, const double* d) {
    return [a, b, d](std::size_t i, std::size_t k) { return k == 0 ? a[i] : (k == 1 ? b[i] : d[i]); };
  };
  write_array<double>(out, encoding, "radius_m", 1, n, [&](std::size_t i, std::size_t) { return c.radius[i]; });
  write_array<std::uint32_t>(out, encoding, "id", 1, n, [&](std::size_t i, std::size_t) { return c.id[i]; });
  write_array<double>(out, encoding, "velocity_m_s", 3, n, vec3(c.vx, c.vy, c.vz));
  write_array<double>(out, encoding, "angular_velocity_rad_s", 3, n, vec3(c.wx, c.wy, c.wz));
  write_array<double>(out, encoding, "force_N", 3, n, vec3(c.fx, c.fy, c.fz));
  for (const auto& field : extra_fields)
    write_array<double>(out, encoding, field.name, 1, n, [&](std::size_t i, std::size_t) { return field.values[i]; });
  out << "      </PointData>\n"
      << "      <Points>\n";
  write_array<double>(out, encoding, "position_m", 3, n, vec3(c.x, c.y, c.z));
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

}  // namespace

void write_particles_vtu(const std::filesystem::path& path, const dem::ParticleStore& store,
                         const std::vector<NamedField>& extra_fields, VtuEncoding encoding) {
  check_store(store);
  write_columns(path, columns_of(store, store.size()), extra_fields, encoding);
}

void PebbleSnapshot::copy_from(const dem::ParticleStore& store) {
  check_store(store);
  const auto n = static_cast<std::ptrdiff_t>(store.size());
  const auto copy = [n](auto& to, const auto& from) { to.assign(from.begin(), from.begin() + n); };
  copy(x, store.x), copy(y, store.y), copy(z, store.z), copy(radius, store.radius);
  copy(vx, store.vx), copy(vy, store.vy), copy(vz, store.vz);
  copy(wx, store.wx), copy(wy, store.wy), copy(wz, store.wz);
  copy(fx, store.fx), copy(fy, store.fy), copy(fz, store.fz);
  copy(id, store.id);
}

void write_particles_vtu(const std::filesystem::path& path, const PebbleSnapshot& snapshot, VtuEncoding encoding) {
  write_columns(path, columns_of(snapshot, snapshot.size()), snapshot.extra_fields, encoding);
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
