// The checkpoint writer streams its payload (io::write_checkpoint, io::ArchiveWriter with a sink):
// the file must hold the very bytes of encode_checkpoint, which keeps the whole encoding, and read
// back; and a streaming archive must hand over the bytes of a buffered one, in bounded pieces.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../validation/dem_test_scenes.h"
#include "io/binary_archive.h"
#include "io/checkpoint.h"
#include "scratch_dir.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace io_checkpoint_writer_test {

using namespace pebbledem;

template <class A>
void serialize_sample(A& a, std::vector<double>& big, std::vector<std::uint32_t>& small, std::string& text) {
  std::uint64_t marker = 0x1234;
  double value = 2.5;
  bool flag = true;
  a.scalar(marker), a.scalar(value), a.scalar(flag);
  io::serialize(a, big);
  for (int k = 0; k < 40; ++k) a.scalar(value);  // many small appends across piece boundaries
  io::serialize(a, small);
  io::serialize(a, text);
}

TEST(CheckpointWriter, AStreamingArchiveHandsOverTheBytesOfABufferedOneInBoundedPieces) {
  std::vector<double> big(1000);
  for (std::size_t k = 0; k < big.size(); ++k) big[k] = 0.1 * static_cast<double>(k);
  std::vector<std::uint32_t> small{1, 2, 3, 4, 5};
  std::string text = "pebbles";
  io::ArchiveWriter buffered;
  serialize_sample(buffered, big, small, text);

  constexpr std::size_t kPiece = 64;
  std::string streamed;
  std::vector<std::size_t> pieces;
  io::ArchiveWriter streaming(
      [&](std::string_view piece) {
        streamed.append(piece);
        pieces.push_back(piece.size());
      },
      kPiece);
  serialize_sample(streaming, big, small, text);
  EXPECT_TRUE(streaming.bytes().size() < kPiece) << "holds no more than a piece";
  streaming.finish();
  EXPECT_TRUE(streaming.bytes().empty());
  EXPECT_EQ(streamed, buffered.bytes());
  ASSERT_GT(pieces.size(), 3u);
  for (const std::size_t piece : pieces)  // a piece, one append past it, or the big array itself
    EXPECT_TRUE(piece < kPiece + sizeof(double) || piece == big.size() * sizeof(double)) << piece;
}

TEST(CheckpointWriter, TheFileHoldsTheEncodedBytesAndReadsBack) {
  // A lattice of 2,744 pebbles: a state of some 1.5 MB, more than one of the writer's pieces.
  const int side = 14;
  const double r = 0.5e-3, spacing = 2.05 * r;
  dem::ParticleStore p;
  for (int k = 0; k < side; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) p.add({(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing}, r, 2400, 1e8, 0.24);
  const double L = side * spacing;
  std::vector<dem::PlaneWall> walls{{"bottom", {0, 0, 1}, 0.0, 0.0, 220e9, 0.27, 0.2, true}};
  scenes::SceneOptions o;
  o.gravity_z = -9.81, o.timestep_s = 1e-6, o.friction = 0.2;
  dem::Domain domain;
  domain.lo = {0, 0, 0}, domain.hi = {L, L, 1.2 * L}, domain.periodic = {true, true, false};
  auto sim = scenes::make_scene(std::move(p), std::move(walls), o, domain);
  for (int k = 0; k < 20; ++k) sim.step();

  io::Checkpoint c;
  c.config_hash = 11, c.packing_hash = 22, c.config_text = "[bed]\n", c.summary_json = "{}";
  sim.save_state(c.simulation);
  c.is_packing = true;  // a packing's checkpoint: the reader checks no loading programme
  const std::string encoded = io::encode_checkpoint(c);
  ASSERT_GT(encoded.size(), std::size_t{1} << 20) << "the state fits one piece: the test does not stream";

  const auto dir = io_test::scratch("checkpoint_writer");
  io::write_checkpoint(dir / "checkpoint.bin", c);
  std::ifstream in(dir / "checkpoint.bin", std::ios::binary);
  const std::string written((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(written.size(), encoded.size());
  EXPECT_TRUE(written == encoded) << "the streamed file differs from encode_checkpoint's bytes";
  const io::Checkpoint back = io::read_checkpoint(dir / "checkpoint.bin");
  EXPECT_EQ(back.simulation.steps, 20u);
  EXPECT_EQ(back.simulation.particles.x, c.simulation.particles.x);
  EXPECT_EQ(back.config_hash, 11u);
}

}  // namespace io_checkpoint_writer_test
}  // namespace
