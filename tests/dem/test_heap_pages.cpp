// A list build gives the heap's free pages back (common/heap_pages.h): the pages of blocks freed
// under glibc's mmap threshold stay resident otherwise, wherever in the heap they lie, for as
// long as nothing reuses them.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "dem/simulation.h"

// A namespace of its own: the folder's files share a unity translation unit (PEBBLEDEM_UNITY).
namespace {
namespace dem_heap_pages_test {
using namespace pebbledem;

// The process's resident set [KiB] (/proc/self/statm).
long resident_kib() {
  long pages_total = 0, pages_resident = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages_total, &pages_resident) != 2) pages_resident = -1;
    std::fclose(f);
  }
  return pages_resident * (sysconf(_SC_PAGESIZE) / 1024);
}

TEST(HeapPages, AListBuildGivesTheFreedBlocksPagesBack) {
#if !defined(__GLIBC__) || defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "glibc's own allocator only (a sanitizer brings its own)";
#endif
  dem::ParticleStore store;
  const double r = 2.5e-4;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i) store.add({(i + 0.5) * 2.1 * r, (j + 0.5) * 2.1 * r, r + k * 2.1 * r}, r, 3440, 30e9, 0.24);
  dem::Domain domain;
  domain.lo = {0, 0, 0}, domain.hi = {12.6 * r, 12.6 * r, 6 * r}, domain.periodic = {true, true, false};
  dem::PlaneWall bottom;
  bottom.name = "bottom", bottom.normal = {0, 0, 1}, bottom.offset = 0;
  dem::SimulationSettings settings;
  settings.timestep_s = 2e-8;
  dem::Simulation sim(store, domain, {bottom}, settings);
  sim.step();

  // 32 MiB in blocks of 64 KiB (under any mmap threshold glibc uses), each written, so resident,
  // then freed; a small block kept after each keeps them apart (a list build's scratch is freed
  // among blocks that live on), so that none is trimmed with the heap's top.
  constexpr std::size_t kBlocks = 512, kBlockBytes = 64 << 10;
  std::vector<void*> blocks(kBlocks), kept(kBlocks);
  for (std::size_t b = 0; b < kBlocks; ++b) {
    std::memset(blocks[b] = std::malloc(kBlockBytes), 1, kBlockBytes);
    kept[b] = std::malloc(64);
  }
  for (void* b : blocks) std::free(b);
  const long before = resident_kib();

  sim.invalidate_neighbors();
  sim.step();  // a list build
  const long after = resident_kib();
  std::printf("[ measured ] resident %ld KiB before the build, %ld KiB after\n", before, after);
  EXPECT_GT(before - after, 24 * 1024);  // of the 32 MiB freed; without the give-back, none
  EXPECT_EQ(sim.rebuild_count(), 2u);
  for (void* k : kept) std::free(k);
}

}  // namespace dem_heap_pages_test
}  // namespace
