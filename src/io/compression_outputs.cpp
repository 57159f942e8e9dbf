#include "io/compression_outputs.h"

#include <algorithm>
#include <numeric>
#include <sstream>

#include <fmt/format.h>

#include "common/error.h"
#include "dem/pair_normal_force.h"
#include "io/atomic_file.h"
#include "io/gnuplot.h"
#include "io/packing_csv.h"
#include "io/vtu_writer.h"

namespace pebbledem::io {
namespace fs = std::filesystem;

CompressionFiles::CompressionFiles(fs::path dir, bool write_vtu)
    : dir_(std::move(dir)), write_vtu_(write_vtu), partial_path_(dir_ / "stress_strain.csv.partial") {
  stress_strain_.open(partial_path_, std::ios::out | std::ios::trunc);
  if (!stress_strain_) throw std::runtime_error("cannot write " + partial_path_.string());
  stress_strain_ << csv_header() << "\n";
}

CompressionFiles::CompressionFiles(fs::path dir, bool write_vtu, std::size_t rows, const std::vector<double>& snapshot_times)
    : dir_(std::move(dir)), write_vtu_(write_vtu), partial_path_(dir_ / "stress_strain.csv.partial") {
  std::error_code ec;
  // Interrupted between the rename of the finished table and the removal of the checkpoint.
  if (!fs::exists(partial_path_, ec) && fs::exists(dir_ / "stress_strain.csv", ec)) fs::rename(dir_ / "stress_strain.csv", partial_path_);
  std::ifstream in(partial_path_, std::ios::binary);
  if (!in) throw InputError(partial_path_.string() + ": missing; the results folder does not match its checkpoint");
  // Byte offset just after the header and `rows` rows.
  std::string line;
  std::uint64_t offset = 0;
  std::size_t lines = 0;
  while (lines < rows + 1 && std::getline(in, line)) {
    if (in.eof()) break;  // a last line without its newline was cut by the interruption
    offset += line.size() + 1;
    ++lines;
  }
  if (lines < rows + 1)
    throw InputError(fmt::format("{}: holds {} rows, the checkpoint counts {}; the results folder does not match its checkpoint",
                                 partial_path_.string(), lines ? lines - 1 : 0, rows));
  in.close();
  fs::resize_file(partial_path_, offset, ec);
  if (ec) throw std::runtime_error("cannot truncate " + partial_path_.string() + ": " + ec.message());
  stress_strain_.open(partial_path_, std::ios::out | std::ios::app);
  if (!stress_strain_) throw std::runtime_error("cannot write " + partial_path_.string());
  for (std::size_t k = 0; k < snapshot_times.size(); ++k) {
    // A snapshot of a run split between MPI ranks is a .pvtu over per-rank pieces.
    const std::string pvtu = fmt::format("particles_{:04d}.pvtu", k);
    snapshots_.push_back({snapshot_times[k], fs::exists(dir_ / pvtu, ec) ? pvtu : fmt::format("particles_{:04d}.vtu", k)});
  }
}

void CompressionFiles::write_after_rows(std::function<void()> job) {
  stress_strain_.flush();
  if (!stress_strain_) throw std::runtime_error("write failed: " + partial_path_.string());
  writer_.submit([partial = partial_path_, job = std::move(job)] {
    fsync_file(partial);
    job();
  });
}

CompressionFiles::~CompressionFiles() {
  // A run that did not finish leaves no stress_strain.csv, only the .partial of what it reached.
  if (!finished_) stress_strain_.flush();
}

std::string CompressionFiles::csv_header() {
  return "time_s,platen_position_m,strain,strain_from_contact,platen_stress_Pa,bottom_stress_Pa,side_wall_stress_Pa,"
         "side_wall_shear_Pa,stress_xx_Pa,stress_yy_Pa,stress_zz_Pa,stress_xy_Pa,stress_xz_Pa,stress_yz_Pa,"
         "packing_fraction,coordination_number,mean_contact_force_N,max_contact_force_N,kinetic_energy_J,"
         "inertial_number,crushed_fraction,phase";
}

std::string CompressionFiles::csv_row(const scenario::CompressionSample& s) {
  const auto& b = s.bed;
  return fmt::format("{:.9g},{:.12g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},"
                     "{:.6f},{:.5f},{:.6g},{:.6g},{:.6g},{:.4g},{:.6g},{}",
                     b.time_s, b.platen_position_m, s.strain, s.strain_from_contact, b.platen_stress_Pa, b.bottom_stress_Pa,
                     b.side_wall_stress_Pa, b.side_wall_shear_Pa, b.stress_Pa[0], b.stress_Pa[1], b.stress_Pa[2], b.stress_Pa[3],
                     b.stress_Pa[4], b.stress_Pa[5], b.packing_fraction, b.coordination_number, b.mean_contact_force_N,
                     b.max_contact_force_N, b.kinetic_energy_J, s.inertial_number, s.crushed_fraction, s.phase);
}

void CompressionFiles::on_sample(const scenario::CompressionSample& sample) {
  stress_strain_ << csv_row(sample) << "\n";
}

namespace {

constexpr const char* kContactsHeader = "i,j,wall,fn_N,ft_N,overlap_m,E_star_Pa,R_star_m\n";

void write_contact_rows(std::ostream& out, const std::vector<analysis::ContactRecord>& contacts,
                        const std::vector<std::string>& wall_names) {
  for (const auto& c : contacts)
    out << fmt::format("{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", c.i, c.j >= 0 ? std::to_string(c.j) : std::string(),
                       c.j >= 0 ? std::string() : wall_names.at(c.wall), c.normal_force_N, c.tangential_force_N, c.overlap_m,
                       c.E_star_Pa, c.R_star_m);
}

}  // namespace

void write_contacts_csv(const fs::path& path, const std::vector<analysis::ContactRecord>& contacts,
                        const std::vector<std::string>& wall_names) {
  AtomicFile file(path);
  file.stream() << kContactsHeader;
  write_contact_rows(file.stream(), contacts, wall_names);
  file.commit();
}

std::vector<double> max_contact_force_per_pebble(const dem::Simulation& sim) {
  std::vector<double> fmax;
  max_contact_force_per_pebble(sim, fmax);
  return fmax;
}

void max_contact_force_per_pebble(const dem::Simulation& sim, std::vector<double>& fmax) {
  const auto& s = sim.particles();
  fmax.assign(s.size(), 0.0);
  const auto& pairs = sim.pair_contacts();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const double f = dem::pair_normal_force(s, pairs, k);
    if (f <= 0) continue;
    // Only this rank's pebbles (in a decomposed run a side may be a halo copy of another's).
    if (const std::size_t first = pairs.first[k]; first < s.size()) fmax[first] = std::max(fmax[first], f);
    if (const std::size_t other = s.owner[pairs.second[k]]; other < s.size()) fmax[other] = std::max(fmax[other], f);
  }
  const auto& wc = sim.wall_contacts();
  for (std::size_t k = 0; k < wc.size(); ++k) fmax[wc.pebble[k]] = std::max(fmax[wc.pebble[k]], wc.normal_force[k]);
}

void fill_snapshot(const dem::Simulation& sim, PebbleSnapshot& snapshot) {
  const auto& s = sim.particles();
  snapshot.copy_from(s);
  snapshot.extra_fields.resize(2);
  snapshot.extra_fields[0].name = "youngs_modulus_Pa";
  snapshot.extra_fields[0].values.assign(s.youngs_modulus.begin(), s.youngs_modulus.begin() + static_cast<std::ptrdiff_t>(s.size()));
  snapshot.extra_fields[1].name = "max_contact_force_N";
  max_contact_force_per_pebble(sim, snapshot.extra_fields[1].values);
}

void CompressionFiles::on_peak(const dem::Simulation& sim, const scenario::CompressionSample&) {
  // A part of the pebbles' ids at a time (pairs, then walls): the loop makes a part's records
  // while the writer writes the last, and waits for it before handing the next over, so that two
  // parts of the records are held at most, not all (56 B a contact, some 150 B a pebble at the
  // run's stress peak; docs/performance.md, "A run's memory, session 26"). The same file.
  constexpr std::uint32_t kParts = 8;
  const auto& s = sim.particles();
  std::uint32_t ids = 0;
  for (std::size_t i = 0; i < s.size(); ++i) ids = std::max(ids, s.id[i] + 1);
  const std::uint32_t per_part = ids / kParts + 1;
  auto file = std::make_shared<AtomicFile>(dir_ / "contacts_at_peak.csv");
  auto names = std::make_shared<const std::vector<std::string>>(analysis::wall_names(sim));
  writer_.submit([file] { file->stream() << kContactsHeader; });
  for (const bool walls : {false, true})
    for (std::uint32_t part = 0; part < kParts; ++part) {
      auto records = std::make_shared<const std::vector<analysis::ContactRecord>>(
          analysis::touching_contacts(sim, part * per_part, (part + 1) * per_part, walls));
      writer_.drain();  // the last part written: its records freed
      contacts_in_flight_ = records;
      writer_.submit([file, names, records] { write_contact_rows(file->stream(), *records, *names); });
    }
  writer_.submit([file] { file->commit(); });
  stress_strain_.flush();
}

void CompressionFiles::write_contacts_at_peak(std::vector<analysis::ContactRecord> contacts, std::vector<std::string> wall_names) {
  auto records = std::make_shared<const std::vector<analysis::ContactRecord>>(std::move(contacts));
  contacts_in_flight_ = records;
  writer_.submit([path = dir_ / "contacts_at_peak.csv", records = std::move(records), names = std::move(wall_names)] {
    write_contacts_csv(path, *records, names);
  });
  stress_strain_.flush();
}

void CompressionFiles::on_snapshot(const dem::Simulation& sim, std::size_t index) {
  if (!write_vtu_) return;
  // The pebbles as they are now, copied for the writer thread into a fresh buffer that the
  // writer frees once the file is out: a buffer refilled for the next snapshot would stay through
  // the run, on top of every later peak (124 B a pebble; docs/performance.md, "A run's memory").
  // Snapshots are few (`vtu_snapshots`, 5 by default): the loop pays their page faults instead.
  // One at a time, as with the refilled buffer: a snapshot due while the last is still being
  // written waits for it (the queue's bound would make it wait anyway). So does the snapshot of
  // the peak, taken right after its contacts: their last records and the copy would otherwise be
  // held together (docs/performance.md, "A run's memory, session 26"), for a wait of a part of one
  // file once a run.
  if (!snapshot_in_flight_.expired() || !contacts_in_flight_.expired()) writer_.drain();
  auto snapshot = std::make_shared<PebbleSnapshot>();
  fill_snapshot(sim, *snapshot);
  snapshot_in_flight_ = snapshot;
  const std::string name = fmt::format("particles_{:04d}.vtu", index);
  writer_.submit([path = dir_ / name, buffer = std::shared_ptr<const PebbleSnapshot>(std::move(snapshot))] {
    write_particles_vtu(path, *buffer);
  });
  record_snapshot(sim.time(), name);  // the .pvd that lists the file, queued after it
}

void CompressionFiles::record_snapshot(double time_s, const std::string& file) {
  snapshots_.push_back({time_s, file});
  writer_.submit([path = dir_ / "particles.pvd", entries = snapshots_] { write_pvd(path, entries); });
  stress_strain_.flush();
}

void CompressionFiles::finish(const dem::Simulation& sim, const scenario::CompressionResult& result, nlohmann::json summary) {
  writer_.drain();  // every snapshot on disk before the run is declared complete
  stress_strain_.close();
  fs::rename(partial_path_, dir_ / "stress_strain.csv");
  finished_ = true;
  // By id: the same file whatever the order of the pebbles in memory (or their split between ranks),
  // written from the engine's store through that order (a copy of the store would add some 200 B a
  // pebble to the run's peak: docs/performance.md, "A run's memory").
  const dem::ParticleStore& final_state = sim.particles();
  std::vector<std::uint32_t> by_id(final_state.size());
  std::iota(by_id.begin(), by_id.end(), 0u);
  std::sort(by_id.begin(), by_id.end(), [&](std::uint32_t a, std::uint32_t b) { return final_state.id[a] < final_state.id[b]; });
  write_packing_csv(dir_ / "particles.csv", final_state, by_id);

  // Stress-strain plot: platen and bottom stress against strain from seating.
  std::ifstream in(dir_ / "stress_strain.csv");
  std::string line, rows;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream cells(line);
    std::string cell;
    std::vector<std::string> v;
    while (std::getline(cells, cell, ',')) v.push_back(cell);
    if (v.size() > 5) rows += v[2] + " " + v[4] + " " + v[5] + "\n";
  }
  const std::string script = gnuplot_data_block("data", rows) +
                             "set xlabel 'strain from seating [%]'\nset ylabel 'stress [MPa]'\nset grid\nset key top left\n"
                             "plot $data using ($1*100):($2/1e6) with linespoints pt 7 ps 0.4 title 'platen', "
                             "$data using ($1*100):($3/1e6) with lines dt 2 title 'bottom wall'\n";
  render_png(dir_ / "stress_strain.png", script);

  summary["strain_at_peak"] = result.strain_at_peak;
  summary["strain_at_peak_from_contact"] = result.strain_at_peak_from_contact;
  summary["residual_strain"] = result.residual_strain;  // at the seating stress on unloading
  summary["strain_at_unloaded"] = result.strain_at_unloaded;
  summary["peak_stress_Pa"] = result.peak_stress_Pa;
  summary["max_contact_force_N"] = result.max_contact_force_N;
  summary["bed_height_at_contact_m"] = result.bed_height_at_contact_m;
  summary["bed_height_at_seating_m"] = result.bed_height_at_seating_m;
  summary["max_inertial_number"] = result.max_inertial_number;
  summary["reached_peak"] = result.reached_peak;
  summary["unloaded"] = result.unloaded;
  summary["steps"] = result.steps;
  summary["simulated_time_s"] = result.simulated_time_s;
  summary["wall_time_s"] = result.wall_time_s;
  summary["particle_steps_per_s"] = result.particle_steps_per_s;
  summary["timestep_min_s"] = result.min_timestep_s;
  summary["timestep_max_s"] = result.max_timestep_s;
  summary["timestep_changes"] = result.timestep_changes;
  summary["network_critical_timestep_min_s"] = result.min_critical_timestep_s;
  summary["stress_strain_rows"] = result.samples;
  summary["crushed_during_loading"] = result.crushed_pebbles;
  summary["vtu_snapshots"] = snapshots_.size();
  if (result.reached_peak) {
    summary["packing_fraction_at_peak"] = result.peak.bed.packing_fraction;
    summary["coordination_number_at_peak"] = result.peak.bed.coordination_number;
    summary["mean_contact_force_at_peak_N"] = result.peak.bed.mean_contact_force_N;
  }
  const auto& t = sim.phase_times();
  summary["time_neighbor_s"] = t.neighbor_s;
  summary["time_forces_s"] = t.forces_s;
  summary["time_integration_s"] = t.integration_s;
  write_file_atomically(dir_ / "summary.json", summary.dump(2) + "\n");
}

}  // namespace pebbledem::io
