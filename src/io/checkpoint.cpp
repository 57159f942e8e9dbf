#include "io/checkpoint.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string_view>
#include <type_traits>

#include <fmt/format.h>

#include "common/error.h"
#include "io/atomic_file.h"
#include "io/binary_archive.h"
#include "io/config_reader.h"
#include "io/table_reader.h"

namespace pebbledem::io {

// --- serialize() of the engine's and the programme's types (found by ADL through the archive) ---

template <class A>
void serialize(A& a, dem::ParticleStore& p) {
  for (auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.radius, &p.elastic_compliance,
                  &p.shear_compliance, &p.mass, &p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz, &p.density, &p.youngs_modulus,
                  &p.poisson_ratio, &p.crush_energy})
    serialize(a, *v);
  serialize(a, p.owner);
  serialize(a, p.id);
}

template <class A>
void serialize(A& a, dem::Vec3& v) {
  serialize(a, v.x), serialize(a, v.y), serialize(a, v.z);
}

template <class A>
void serialize(A& a, dem::PlaneWall& w) {
  serialize(a, w.name, 256);
  serialize(a, w.normal);
  for (double* d : {&w.offset, &w.velocity, &w.E_Pa, &w.poisson_ratio, &w.friction}) serialize(a, *d);
  serialize(a, w.active);
}

template <class A>
void serialize(A& a, dem::Domain& d) {
  serialize(a, d.lo), serialize(a, d.hi);
  for (auto& p : d.periodic) serialize(a, p);
}

template <class A>
void serialize(A& a, dem::SimulationSettings& s) {
  serialize(a, s.forces.friction), serialize(a, s.forces.damping_factor), serialize(a, s.forces.limit_force);
  serialize(a, s.forces.rolling_friction), serialize(a, s.forces.gravity_z), serialize(a, s.forces.local_damping);
  serialize(a, s.timestep_s), serialize(a, s.skin_m), serialize(a, s.sort_every_rebuilds);
}

template <class A, class C>
void serialize_contact_arrays(A& a, C& c) {
  for (auto* v : {&c.shear_x, &c.shear_y, &c.shear_z, &c.force_x, &c.force_y, &c.force_z, &c.overlap, &c.arm_x, &c.arm_y,
                  &c.arm_z, &c.roll_x, &c.roll_y, &c.roll_z})
    serialize(a, *v);
  if constexpr (std::is_same_v<C, dem::WallContacts>) serialize(a, c.normal_force);  // pairs keep none
  serialize(a, c.gather_start), serialize(a, c.gather_index);
}

template <class A>
void serialize(A& a, dem::PairContacts& c) {
  serialize(a, c.first), serialize(a, c.second);
  serialize_contact_arrays(a, c);
}

template <class A>
void serialize(A& a, dem::WallContacts& c) {
  serialize(a, c.pebble), serialize(a, c.wall);
  serialize_contact_arrays(a, c);
}

template <class A>
void serialize(A& a, dem::HistorySnapshot& h) {
  for (auto* v : {&h.pair_start, &h.pair_other, &h.wall_start, &h.wall_index}) serialize(a, *v);
  for (auto* v : {&h.pair_sx, &h.pair_sy, &h.pair_sz, &h.wall_sx, &h.wall_sy, &h.wall_sz}) serialize(a, *v);
}

template <class A>
void serialize(A& a, dem::WallLoad& l) {
  serialize(a, l.normal), serialize(a, l.contacts);
}

template <class A>
void serialize(A& a, dem::SimulationState& s) {
  serialize(a, s.particles), serialize(a, s.domain), serialize(a, s.walls), serialize(a, s.settings);
  serialize(a, s.pairs), serialize(a, s.wall_contacts), serialize(a, s.ghost_offsets), serialize(a, s.wall_loads);
  serialize(a, s.pending_history);
  serialize(a, s.x0), serialize(a, s.y0), serialize(a, s.z0), serialize(a, s.wall_offset0), serialize(a, s.length0);
  serialize(a, s.affine_closing_m), serialize(a, s.list_reach_m);
  serialize(a, s.max_displacement2), serialize(a, s.force_rebuild), serialize(a, s.time), serialize(a, s.steps);
  serialize(a, s.rebuilds);
  serialize(a, s.times.neighbor_s), serialize(a, s.times.forces_s), serialize(a, s.times.integration_s);
}

template <class A>
void serialize(A& a, analysis::OedometerFrame& f) {
  serialize(a, f.bottom), serialize(a, f.platen), serialize(a, f.side_walls), serialize(a, f.area_m2);
  serialize(a, f.side_length_m);
}

template <class A>
void serialize(A& a, analysis::BedSample& b) {
  for (double* d : {&b.time_s, &b.platen_position_m, &b.platen_stress_Pa, &b.bottom_stress_Pa, &b.side_wall_stress_Pa,
                    &b.side_wall_shear_Pa, &b.packing_fraction, &b.coordination_number, &b.mean_contact_force_N,
                    &b.max_contact_force_N, &b.kinetic_energy_J})
    serialize(a, *d);
  serialize(a, b.stress_Pa), serialize(a, b.contacts);
}

template <class A>
void serialize(A& a, scenario::CompressionSample& s) {
  serialize(a, s.bed), serialize(a, s.strain), serialize(a, s.strain_from_contact), serialize(a, s.inertial_number);
  serialize(a, s.phase, 32), serialize(a, s.crushed_fraction);
}

template <class A>
void serialize(A& a, scenario::CompressionResult& r) {
  for (double* d : {&r.bed_height_at_contact_m, &r.bed_height_at_seating_m, &r.peak_stress_Pa, &r.strain_at_peak,
                    &r.strain_at_peak_from_contact, &r.residual_strain, &r.max_contact_force_N, &r.max_inertial_number,
                    &r.simulated_time_s, &r.wall_time_s, &r.particle_steps_per_s, &r.min_timestep_s, &r.max_timestep_s,
                    &r.min_critical_timestep_s, &r.strain_at_unloaded})
    serialize(a, *d);
  serialize(a, r.residual_recorded);
  serialize(a, r.timestep_changes);
  serialize(a, r.reached_peak), serialize(a, r.unloaded), serialize(a, r.peak), serialize(a, r.steps);
  serialize(a, r.crushed_pebbles), serialize(a, r.samples), serialize(a, r.snapshots);
}

template <class A>
void serialize(A& a, scenario::CompressionState& s) {
  serialize(a, s.start_steps), serialize(a, s.initial_pebbles), serialize(a, s.mean_diameter_m);
  serialize(a, s.mean_density_kg_m3), serialize(a, s.bottom_m), serialize(a, s.height_at_contact_m);
  serialize(a, s.sample_every), serialize(a, s.snapshot_every), serialize(a, s.max_steps), serialize(a, s.iteration);
  serialize(a, s.phase, 32), serialize(a, s.height_at_seating_m), serialize(a, s.seating_candidate_m);
  serialize(a, s.hold_started_s);
  serialize(a, s.last_row_stress_Pa), serialize(a, s.last_row_z_m), serialize(a, s.before_seating);
  serialize(a, s.crushed_by_id), serialize(a, s.crushed_count), serialize(a, s.snapshot_times_s);
  serialize(a, s.wall_work_J), serialize(a, s.initial_energy_J), serialize(a, s.wall_time_s), serialize(a, s.finished);
  serialize(a, s.base_timestep_s), serialize(a, s.events_due);
  serialize(a, s.result);
}

template <class A>
void serialize(A& a, scenario::PackingProgress& p) {
  serialize(a, p.phase), serialize(a, p.k), serialize(a, p.compaction_steps), serialize(a, p.lid_relaxation_steps);
  serialize(a, p.lid_height_m), serialize(a, p.y_start_m), serialize(a, p.wall_time_s_before);
  serialize(a, p.timestep_description, 4096);
}

template <class A>
void serialize_payload(A& a, Checkpoint& c) {
  serialize(a, c.config_text, kMaxConfigBytes);
  serialize(a, c.summary_json, kMaxConfigBytes);
  serialize(a, c.simulation);
  serialize(a, c.is_packing);
  if (c.is_packing) {
    serialize(a, c.packing);
    return;
  }
  serialize(a, c.frame);
  serialize(a, c.timestep_description, 4096);
  serialize(a, c.compression);
}

namespace {

constexpr char kMagic[8] = {'P', 'B', 'D', 'M', 'C', 'K', 'P', 'T'};
// The largest bed a config accepts ([bed] n_pebbles).
constexpr std::size_t kMaxPebbles = 50'000'000;

// A version string from the file, printable on one line.
std::string printable(const std::string& text) {
  std::string out;
  for (char ch : text) out.push_back(static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) >= 0x7f ? '?' : ch);
  return out;
}

bool valid_phase(const std::string& p) {
  return p == "loading" || p == "unloading" || p == "holding" || p == "running";
}

bool finite_all(std::initializer_list<double> values) {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

// The programme's state and the frame, against the simulation they come with.
std::string validate_programme(const Checkpoint& c) {
  const auto& s = c.compression;
  const auto& sim = c.simulation;
  const int walls = static_cast<int>(sim.walls.size());
  const auto& f = c.frame;
  if (f.bottom < -1 || f.bottom >= walls || f.platen < -1 || f.platen >= walls) return "the frame names walls that do not exist";
  for (int w : f.side_walls)
    if (w < 0 || w >= walls) return "the frame names side walls that do not exist";
  if (!(f.area_m2 > 0) || !std::isfinite(f.area_m2) || !std::isfinite(f.side_length_m)) return "the frame's area is not positive";
  if (!valid_phase(s.phase)) return "unknown phase '" + s.phase.substr(0, 16) + "'";
  if (s.sample_every == 0) return "a row interval of 0 steps";
  using Run = scenario::CompressionRun;
  if (s.events_due & ~(Run::kRowDue | Run::kPeakDue | Run::kUnloadedDue | Run::kHoldEndDue)) return "unknown events due";
  if (s.crushed_count > s.initial_pebbles) return "more pebbles crushed than there were";
  std::size_t max_id = 0;
  for (auto id : sim.particles.id) max_id = std::max<std::size_t>(max_id, id);
  if (!s.crushed_by_id.empty() && (s.crushed_by_id.size() <= max_id || s.crushed_by_id.size() > s.initial_pebbles))
    return "the crushed flags do not cover the pebbles";
  if (s.snapshot_times_s.size() != s.result.snapshots) return "snapshot count and times disagree";
  if (!finite_all({s.mean_diameter_m, s.mean_density_kg_m3, s.bottom_m, s.height_at_contact_m, s.height_at_seating_m,
                   s.seating_candidate_m, s.hold_started_s, s.last_row_stress_Pa, s.last_row_z_m, s.wall_work_J, s.initial_energy_J, s.wall_time_s, s.base_timestep_s}))
    return "non-finite programme values";
  if (s.seating_candidate_m < 0 || s.height_at_seating_m < 0) return "a negative bed height at seating";
  for (const auto& sample : s.before_seating)
    if (!valid_phase(sample.phase)) return "a held-back row has an unknown phase";
  if (!valid_phase(s.result.peak.phase) && !s.result.peak.phase.empty()) return "the peak row has an unknown phase";
  return {};
}

}  // namespace

std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h) {
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string hashed_config_text(const scenario::RunConfig& config) {
  scenario::RunConfig c = config;
  c.source.clear();
  c.output.checkpoint_interval_s = 0;
  c.parallel = scenario::ParallelConfig{};  // the split between ranks changes no result
  return describe_config(c);
}

std::uint64_t config_hash(const scenario::RunConfig& config) { return fnv1a(hashed_config_text(config)); }

namespace {
// The packing's arrays in a fixed order: a store and the packing file it was read from (whose
// columns the store takes unchanged) hash alike.
template <class Pebbles>
std::uint64_t hash_packing_arrays(const Pebbles& p, std::size_t n) {
  std::uint64_t h = fnv1a("packing");
  const auto add = [&h, n](const auto& v) { h = fnv1a(std::string_view(reinterpret_cast<const char*>(v.data()), n * sizeof(v[0])), h); };
  for (const auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.radius, &p.density,
                        &p.youngs_modulus, &p.poisson_ratio, &p.crush_energy})
    add(*v);
  add(p.id);
  return h;
}
}  // namespace

std::uint64_t packing_hash(const dem::ParticleStore& p) { return hash_packing_arrays(p, p.size()); }
std::uint64_t packing_hash(const Packing& p) { return hash_packing_arrays(p, p.size()); }

namespace {
// Magic, format, version, the hashes, and the payload's size and checksum: the same length for
// any size and checksum, so a streamed file patches it in place once the payload is out.
std::string checkpoint_header(Checkpoint& c, std::uint64_t size, std::uint64_t sum) {
  ArchiveWriter header;
  header.array(kMagic, sizeof kMagic);
  std::uint32_t format = kCheckpointFormat;
  serialize(header, format);
  serialize(header, c.pebbledem_version);
  serialize(header, c.config_hash), serialize(header, c.packing_hash);
  serialize(header, size), serialize(header, sum);
  return std::move(header.bytes());
}
}  // namespace

std::string encode_checkpoint(const Checkpoint& checkpoint) {
  Checkpoint& c = const_cast<Checkpoint&>(checkpoint);  // the writer only reads
  ArchiveWriter payload;
  serialize_payload(payload, c);
  std::string bytes = checkpoint_header(c, payload.bytes().size(), fnv1a(payload.bytes()));
  bytes += payload.bytes();
  return bytes;
}

Checkpoint decode_checkpoint(std::string_view bytes, const std::string& source) {
  ArchiveReader a(bytes, source);
  char magic[8] = {};
  if (bytes.size() < sizeof magic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(source + ": not a pebbledem checkpoint (no PBDMCKPT magic)");
  a.array(magic, sizeof magic);
  Checkpoint c;
  std::uint32_t format = 0;
  serialize(a, format);
  if (format != kCheckpointFormat)
    throw InputError(fmt::format("{}: checkpoint format {} (this pebbledem reads format {})", source, format, kCheckpointFormat));
  serialize(a, c.pebbledem_version, 64);
  if (c.pebbledem_version != PEBBLEDEM_VERSION)
    throw InputError(fmt::format("{}: checkpoint written by pebbledem {}, this is {}: resume it with that version or start afresh",
                                 source, printable(c.pebbledem_version), PEBBLEDEM_VERSION));
  serialize(a, c.config_hash), serialize(a, c.packing_hash);
  std::uint64_t size = 0, sum = 0;
  serialize(a, size), serialize(a, sum);
  // The payload starts after magic, format, version (length and text), two hashes, size and sum.
  const std::size_t start = 8 + 4 + 8 + c.pebbledem_version.size() + 8 * 4;
  if (size != bytes.size() - start) throw InputError(fmt::format("{}: checkpoint is truncated or padded ({} payload bytes, header says {})",
                                                                 source, bytes.size() - start, size));
  if (fnv1a(bytes.substr(start)) != sum) throw InputError(source + ": checkpoint checksum does not match (the file is corrupt)");
  serialize_payload(a, c);
  if (!a.at_end()) a.fail("data after the end of the checkpoint");

  if (c.is_packing) {
    const auto& p = c.packing;
    if (c.simulation.particles.size() > kMaxPebbles) throw InputError(fmt::format("{}: checkpoint holds {} pebbles", source, c.simulation.particles.size()));
    if (auto e = dem::validate_state(c.simulation, c.simulation.particles.size()); !e.empty())
      throw InputError(source + ": inconsistent checkpoint: " + e);
    if (p.phase > scenario::PackingProgress::settling || p.compaction_steps + p.lid_relaxation_steps > c.simulation.steps ||
        !finite_all({p.lid_height_m, p.y_start_m, p.wall_time_s_before}) || !(p.y_start_m >= 0))
      throw InputError(source + ": inconsistent checkpoint: the packing's phase or step counts do not fit its state");
    return c;
  }
  const auto& s = c.compression;
  if (s.initial_pebbles > kMaxPebbles || s.initial_pebbles < c.simulation.particles.size())
    throw InputError(fmt::format("{}: checkpoint counts {} pebbles at the start and {} now", source, s.initial_pebbles,
                                 c.simulation.particles.size()));
  if (auto e = dem::validate_state(c.simulation, s.initial_pebbles); !e.empty())
    throw InputError(source + ": inconsistent checkpoint: " + e);
  if (auto e = validate_programme(c); !e.empty()) throw InputError(source + ": inconsistent checkpoint: " + e);
  return c;
}

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& checkpoint) {
  // The bytes of encode_checkpoint, streamed: the payload goes out in pieces, hashed and counted
  // as it goes. Its size and checksum are known only at its end, so the header goes first with
  // both zero (the same length) and is written again over it once they are (AtomicFile: the
  // file takes its final name only when complete).
  Checkpoint& c = const_cast<Checkpoint&>(checkpoint);  // the writer only reads
  AtomicFile file(path);
  std::ofstream& out = file.stream();
  const std::string header_before_payload = checkpoint_header(c, 0, 0);
  out.write(header_before_payload.data(), static_cast<std::streamsize>(header_before_payload.size()));
  std::uint64_t size = 0, sum = fnv1a("");
  ArchiveWriter payload([&](std::string_view piece) {
    sum = fnv1a(piece, sum), size += piece.size();
    out.write(piece.data(), static_cast<std::streamsize>(piece.size()));
  });
  serialize_payload(payload, c);
  payload.finish();
  const std::string header = checkpoint_header(c, size, sum);
  out.seekp(0);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  file.commit();
}

Checkpoint read_checkpoint(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw InputError(path.string() + ": no checkpoint (the run wrote none before it stopped, or it finished)");
  // A checkpoint holds every pebble and contact: allow any size the disk has, read in one piece.
  return decode_checkpoint(read_text_file(path, std::numeric_limits<std::size_t>::max()), path.string());
}

void check_checkpoint_matches(const Checkpoint& c, const scenario::RunConfig& config, const std::string& source) {
  if (c.config_hash != config_hash(config))
    throw InputError(fmt::format("{}: checkpoint was written with another configuration (hash {:016x}, this config {:016x}); "
                                 "resume with the same config or start afresh",
                                 source, c.config_hash, config_hash(config)));
}

void check_checkpoint_packing(const Checkpoint& c, std::uint64_t packing, const std::string& source) {
  if (c.packing_hash != packing)
    throw InputError(fmt::format("{}: checkpoint was written for another packing (hash {:016x}, this packing {:016x})", source,
                                 c.packing_hash, packing));
}

}  // namespace pebbledem::io
