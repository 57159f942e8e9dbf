#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/particles.h"
#include "io/table_reader.h"
#include "io/vtu_writer.h"

#include "scratch_dir.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace io_vtu_writer_test {

using namespace pebbledem;
namespace fs = std::filesystem;

namespace {

using io_test::scratch;

struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;  // character data directly inside
};

// A small XML checker: every tag closes in order, one root, and elements come out in document order.
// Enough to catch a malformed file without an XML library in the build.
std::vector<Element> parse_xml(const std::string& xml) {
  std::vector<Element> elements;
  std::vector<std::size_t> open;
  std::size_t roots = 0;
  std::size_t pos = 0;
  if (xml.rfind("<?xml", 0) == 0) pos = xml.find("?>") + 2;
  const std::regex attribute(R"re(([A-Za-z_][\w.-]*)="([^"<]*)")re");
  while (true) {
    const std::size_t lt = xml.find('<', pos);
    const std::string between = xml.substr(pos, lt == std::string::npos ? std::string::npos : lt - pos);
    if (!open.empty()) {
      elements[open.back()].text += between;
    } else if (between.find_first_not_of(" \n\t\r") != std::string::npos) {
      ADD_FAILURE() << "text outside the root: " << between.substr(0, 40);
    }
    if (lt == std::string::npos) break;
    const std::size_t gt = xml.find('>', lt);
    if (gt == std::string::npos) {
      ADD_FAILURE() << "unterminated tag";
      break;
    }
    std::string tag = xml.substr(lt + 1, gt - lt - 1);
    pos = gt + 1;
    if (tag.front() == '/') {
      const std::string name = tag.substr(1);
      if (open.empty() || elements[open.back()].name != name) {
        ADD_FAILURE() << "closing </" << name << "> does not match";
        break;
      }
      open.pop_back();
      continue;
    }
    const bool self_closing = tag.back() == '/';
    if (self_closing) tag.pop_back();
    Element e;
    e.name = tag.substr(0, tag.find_first_of(" \n\t"));
    for (auto it = std::sregex_iterator(tag.begin(), tag.end(), attribute); it != std::sregex_iterator(); ++it)
      e.attributes[(*it)[1]] = (*it)[2];
    if (open.empty()) ++roots;
    elements.push_back(e);
    if (!self_closing) open.push_back(elements.size() - 1);
  }
  EXPECT_TRUE(open.empty()) << "unclosed elements";
  EXPECT_EQ(roots, 1u);
  return elements;
}

std::vector<unsigned char> base64_decode(const std::string& text) {
  static const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<unsigned char> out;
  unsigned buffer = 0;
  int bits = 0;
  for (char c : text) {
    if (c == '=' || c == ' ' || c == '\n') continue;
    const auto v = alphabet.find(c);
    EXPECT_NE(v, std::string::npos) << "not base64: " << c;
    buffer = (buffer << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((buffer >> bits) & 0xFF));
    }
  }
  return out;
}

const Element& array_named(const std::vector<Element>& elements, const std::string& name) {
  for (const auto& e : elements)
    if (e.name == "DataArray" && e.attributes.count("Name") && e.attributes.at("Name") == name) return e;
  throw std::runtime_error("no DataArray " + name);
}

// The values of a binary DataArray, after checking its UInt64 byte-count header.
template <class T>
std::vector<T> decode(const Element& e) {
  const auto bytes = base64_decode(e.text);
  EXPECT_GE(bytes.size(), 8u);
  std::uint64_t count = 0;
  std::memcpy(&count, bytes.data(), 8);
  EXPECT_EQ(count + 8, bytes.size()) << e.attributes.at("Name");
  std::vector<T> values((bytes.size() - 8) / sizeof(T));
  // memcpy from or to the null data() of an empty vector is undefined, even for 0 bytes (UBSan).
  if (!values.empty()) std::memcpy(values.data(), bytes.data() + 8, values.size() * sizeof(T));
  return values;
}

dem::ParticleStore three_pebbles() {
  dem::ParticleStore s;
  s.add({0.001, 0.002, 0.003}, 0.25e-3, 2400, 90e9, 0.24);
  s.add({-0.001, 0.0, 1.0 / 3.0}, 0.26e-3, 2400, 45e9, 0.24);
  s.add({0.0, -0.002, 0.004}, 0.24e-3, 2400, 70e9, 0.24);
  s.id = {10, 11, 4000000000u};
  s.vx = {1.0, 2.0, 3.0};
  s.vy = {-1.0, -2.0, -3.0};
  s.vz = {0.5, 0.25, 0.125};
  s.wx = {7.0, 8.0, 9.0};
  s.fz = {1e-3, 2e-3, 3e-3};
  return s;
}

}  // namespace

TEST(VtuWriter, BinaryFileIsWellFormedAndDecodes) {
  const auto dir = scratch("vtu_binary");
  const dem::ParticleStore s = three_pebbles();
  io::write_particles_vtu(dir / "p.vtu", s, {{"kappa", {1.0, 0.5, 0.7}}, {"max_contact_force_N", {0.1, 0.2, 0.3}}});
  const auto elements = parse_xml(io::read_text_file(dir / "p.vtu"));
  ASSERT_EQ(elements.front().name, "VTKFile");
  EXPECT_EQ(elements.front().attributes.at("type"), "UnstructuredGrid");
  EXPECT_EQ(elements.front().attributes.at("header_type"), "UInt64");
  std::vector<std::string> names;
  for (const auto& e : elements) {
    if (e.name == "Piece") {
      EXPECT_EQ(e.attributes.at("NumberOfPoints"), "3");
      EXPECT_EQ(e.attributes.at("NumberOfCells"), "3");
    }
    if (e.name == "DataArray") {
      names.push_back(e.attributes.at("Name"));
      EXPECT_EQ(e.attributes.at("format"), "binary");
    }
  }
  EXPECT_EQ(names, (std::vector<std::string>{"radius_m", "id", "velocity_m_s", "angular_velocity_rad_s", "force_N",
                                             "kappa", "max_contact_force_N", "position_m", "connectivity", "offsets",
                                             "types"}));
  EXPECT_EQ(decode<double>(array_named(elements, "radius_m")), s.radius);
  EXPECT_EQ(decode<std::uint32_t>(array_named(elements, "id")), s.id);
  EXPECT_EQ(decode<double>(array_named(elements, "velocity_m_s")),
            (std::vector<double>{1.0, -1.0, 0.5, 2.0, -2.0, 0.25, 3.0, -3.0, 0.125}));
  EXPECT_EQ(array_named(elements, "velocity_m_s").attributes.at("NumberOfComponents"), "3");
  EXPECT_EQ(decode<double>(array_named(elements, "force_N"))[8], 3e-3);
  EXPECT_EQ(decode<double>(array_named(elements, "kappa")), (std::vector<double>{1.0, 0.5, 0.7}));
  EXPECT_EQ(decode<double>(array_named(elements, "position_m"))[5], 1.0 / 3.0);
  EXPECT_EQ(decode<std::int64_t>(array_named(elements, "connectivity")), (std::vector<std::int64_t>{0, 1, 2}));
  EXPECT_EQ(decode<std::int64_t>(array_named(elements, "offsets")), (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(decode<std::uint8_t>(array_named(elements, "types")), (std::vector<std::uint8_t>{1, 1, 1}));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(VtuWriter, AsciiFileReadsBackExactly) {
  const auto dir = scratch("vtu_ascii");
  const dem::ParticleStore s = three_pebbles();
  io::write_particles_vtu(dir / "p.vtu", s, {}, io::VtuEncoding::ascii);
  const auto elements = parse_xml(io::read_text_file(dir / "p.vtu"));
  const Element& positions = array_named(elements, "position_m");
  EXPECT_EQ(positions.attributes.at("format"), "ascii");
  std::vector<double> values;
  std::istringstream in(positions.text);
  for (double v; in >> v;) values.push_back(v);
  ASSERT_EQ(values.size(), 9u);
  EXPECT_EQ(values[5], 1.0 / 3.0);
  std::istringstream types(array_named(elements, "types").text);
  int t = 0, count = 0;
  while (types >> t) count += (t == 1);
  EXPECT_EQ(count, 3);
}

TEST(VtuWriter, LargeArraysStreamAcrossFlushBoundaries) {
  const auto dir = scratch("vtu_large");
  dem::ParticleStore s;
  for (int i = 0; i < 20000; ++i) s.add({i * 1e-3, -i * 1e-3, i * 1e-6}, 1e-4 + i * 1e-9, 2400, 90e9, 0.24);
  io::write_particles_vtu(dir / "p.vtu", s);
  const auto elements = parse_xml(io::read_text_file(dir / "p.vtu"));
  const auto positions = decode<double>(array_named(elements, "position_m"));
  ASSERT_EQ(positions.size(), 60000u);
  for (std::size_t i = 0; i < s.size(); ++i) {
    ASSERT_EQ(positions[3 * i], s.x[i]);
    ASSERT_EQ(positions[3 * i + 1], s.y[i]);
    ASSERT_EQ(positions[3 * i + 2], s.z[i]);
  }
  EXPECT_EQ(decode<double>(array_named(elements, "radius_m")), s.radius);
}

// What the writer thread writes from (io::PebbleSnapshot) is the file the store gives, byte for
// byte; sizes that leave 0, 1 and 2 bytes over a base64 group, and one past the encoder's block.
TEST(VtuWriter, SnapshotCopyWritesTheStoresFile) {
  const auto dir = scratch("vtu_snapshot");
  io::PebbleSnapshot snapshot;
  for (int n : {1, 2, 3, 20000}) {
    dem::ParticleStore s;
    for (int i = 0; i < n; ++i) {
      const std::size_t k = s.add({i * 1e-3, -i * 1e-3, i * 1e-6}, 1e-4 + i * 1e-9, 2400, 90e9 - i, 0.24);
      s.vx[k] = i * 0.5, s.wz[k] = -i * 0.25, s.fy[k] = i * 1e-4;
      s.id[k] = static_cast<std::uint32_t>(7 * i + 3);
    }
    std::vector<double> E(s.youngs_modulus.begin(), s.youngs_modulus.end());
    io::write_particles_vtu(dir / "store.vtu", s, {{"youngs_modulus_Pa", E}});
    snapshot.copy_from(s);  // into the last size's arrays
    snapshot.extra_fields = {{"youngs_modulus_Pa", E}};
    s.x.assign(s.x.size(), 0.0);  // the store moves on; the copy does not
    io::write_particles_vtu(dir / "snapshot.vtu", snapshot);
    EXPECT_EQ(io::read_text_file(dir / "snapshot.vtu"), io::read_text_file(dir / "store.vtu")) << n << " pebbles";
  }
  const auto elements = parse_xml(io::read_text_file(dir / "snapshot.vtu"));
  EXPECT_EQ(decode<double>(array_named(elements, "position_m"))[3 * 19999], 19999e-3);
}

TEST(VtuWriter, OnePebbleDecodes) {
  const auto dir = scratch("vtu_one");
  dem::ParticleStore s;
  s.add({1e-3, 2e-3, 3e-3}, 0.25e-3, 2400, 90e9, 0.24);
  io::write_particles_vtu(dir / "p.vtu", s);
  const auto elements = parse_xml(io::read_text_file(dir / "p.vtu"));
  EXPECT_EQ(decode<double>(array_named(elements, "radius_m")), (std::vector<double>{0.25e-3}));  // 16 bytes: 1 over
  EXPECT_EQ(decode<std::uint8_t>(array_named(elements, "types")), (std::vector<std::uint8_t>{1}));  // 9 bytes: 0 over
}

TEST(VtuWriter, EmptyStoreGivesAnEmptyPiece) {
  const auto dir = scratch("vtu_empty");
  io::write_particles_vtu(dir / "p.vtu", dem::ParticleStore{});
  const auto elements = parse_xml(io::read_text_file(dir / "p.vtu"));
  EXPECT_TRUE(decode<double>(array_named(elements, "radius_m")).empty());
}

TEST(VtuWriter, RejectsBadFields) {
  const auto dir = scratch("vtu_bad");
  const dem::ParticleStore s = three_pebbles();
  EXPECT_THROW(io::write_particles_vtu(dir / "p.vtu", s, {{"kappa", {1.0, 2.0}}}), std::invalid_argument);
  EXPECT_THROW(io::write_particles_vtu(dir / "p.vtu", s, {{"a\"b", {1, 2, 3}}}), std::invalid_argument);
  EXPECT_THROW(io::write_particles_vtu(dir / "p.vtu", s, {{"", {1, 2, 3}}}), std::invalid_argument);
  EXPECT_THROW(io::write_particles_vtu(dir / "p.vtu", s, {{"radius_m", {1, 2, 3}}}), std::invalid_argument);
  EXPECT_THROW(io::write_particles_vtu(dir / "p.vtu", s, {{"k", {1, 2, 3}}, {"k", {1, 2, 3}}}), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "p.vtu"));
  EXPECT_THROW(io::write_particles_vtu("/nonexistent/dir/p.vtu", s), std::runtime_error);
}

TEST(VtuWriter, PvdListsTheSnapshots) {
  const auto dir = scratch("pvd");
  io::write_pvd(dir / "particles.pvd", {{0.0, "particles_0000.vtu"}, {1.5e-3, "a&b \"c\".vtu"}});
  const auto elements = parse_xml(io::read_text_file(dir / "particles.pvd"));
  std::vector<const Element*> datasets;
  for (const auto& e : elements)
    if (e.name == "DataSet") datasets.push_back(&e);
  ASSERT_EQ(datasets.size(), 2u);
  EXPECT_EQ(elements.front().attributes.at("type"), "Collection");
  EXPECT_EQ(datasets[0]->attributes.at("file"), "particles_0000.vtu");
  EXPECT_EQ(std::stod(datasets[1]->attributes.at("timestep")), 1.5e-3);
  EXPECT_EQ(datasets[1]->attributes.at("file"), "a&amp;b &quot;c&quot;.vtu");
  EXPECT_THROW(io::write_pvd(dir / "bad.pvd", {{std::nan(""), "x.vtu"}}), std::invalid_argument);
}

}  // namespace io_vtu_writer_test
}  // namespace
