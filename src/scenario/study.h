#pragma once
// The paper's parametric study (Van Lew et al. 2015 §3.4-4): several beds, each packed, compressed
// to max_stress and unloaded; at peak, contact forces and the crush prediction (Table 1).
// Beds whose packings would be identical (same pebbles, geometry, seed; they differ only in E or
// friction, which act after the frictionless compaction) share one packing: this also makes the
// comparison between them a controlled one.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/bed_sample.h"
#include "analysis/crush_prediction.h"
#include "dem/particles.h"
#include "scenario/compression.h"
#include "scenario/config.h"

namespace pebbledem::scenario {

struct StudyBed {
  std::string label;   // "A.1"
  std::string set;     // "A" or "B"
  std::string config_path;
  RunConfig config;
  double paper_crushed_percent = -1;  // < 0: not given
};

struct StudyConfig {
  std::string source;
  std::string title;
  std::size_t replicates = 1;
  std::size_t draws = 200;
  std::size_t quick_pebbles = 1000;
  std::size_t jobs = 0;
  double paper_strain_set_A_percent = -1;
  double paper_strain_set_B_percent = -1;
  std::vector<StudyBed> beds;
};

// What a bed's cycle leaves for the study's tables: its result, its stress-strain curve (strain,
// platen stress on loading and unloading) and its touching contacts at peak stress.
struct StudyBedCycle {
  CompressionResult result;
  std::vector<std::pair<double, double>> curve;
  std::vector<analysis::ContactRecord> contacts;
};
// A study bed's observer: forwards everything to the run's files (`files`) and keeps the curve and
// the contacts at peak that StudyBedCycle holds, the latter from `contacts_at_peak` (the bed's
// touching contacts; on a split bed, those gathered on rank 0).
class StudyBedObserver : public CompressionObserver {
 public:
  using ContactsAtPeak = std::function<std::vector<analysis::ContactRecord>(const dem::Simulation&)>;
  StudyBedObserver(CompressionObserver& files, ContactsAtPeak contacts_at_peak);
  void on_sample(const CompressionSample& s) override;
  void on_peak(const dem::Simulation& sim, const CompressionSample& s) override;
  void on_snapshot(const dem::Simulation& sim, std::size_t index) override;
  std::vector<std::pair<double, double>> curve;
  std::vector<analysis::ContactRecord> contacts;

 private:
  CompressionObserver& files_;
  ContactsAtPeak contacts_at_peak_;
};

// Runs a bed's cycle from `particles` split between `ranks` ranks, with the outputs of a serial
// run written into `folder` (`summary` completed and written by its CompressionFiles::finish) and
// the serial run's bits. The CLI gives it (thread ranks; scenario knows no ranks).
using SplitBedRunner = std::function<StudyBedCycle(const RunConfig& config, dem::ParticleStore particles,
                                                   const std::filesystem::path& folder, const std::string& progress_label,
                                                   nlohmann::json summary, int ranks)>;

struct StudyOptions {
  bool quick = false;
  std::size_t pebbles_override = 0;  // > 0: this many pebbles per bed (box narrowed to match)
  std::vector<std::string> only_beds;  // labels; empty: all
  bool quiet = false;
  // When set, a bed given more than one thread (the last beds of an uneven round) runs split
  // between that many ranks instead of on OpenMP threads sharing its arrays (docs/scaling.md).
  SplitBedRunner run_split;
  // Beds of at least this many pebbles take the spare cores of an uneven last round (packing and
  // cycle); smaller ones gain nothing from a second core (docs/performance.md).
  std::size_t wide_bed_pebbles = 4000;
};

struct StudyBedResult {
  std::string label, set, parameters, folder;
  std::uint64_t seed = 0;
  std::size_t pebbles = 0;
  double packing_fraction_bulk = 0;
  double bed_height_m = 0;
  double strain_at_peak = 0, residual_strain = 0;
  double mean_contact_force_N = 0, max_contact_force_N = 0;
  double realised_mean_E_Pa = 0, truncated_mass = 0;
  double max_inertial_number = 0;
  analysis::CrushPrediction crush;
  double paper_crushed_percent = -1;
  std::vector<double> contact_forces_N;   // pebble-pebble normal forces at peak
  std::vector<std::pair<double, double>> stress_strain;  // (strain, platen stress Pa)
  double wall_time_s = 0;
  std::uint64_t steps = 0;
  std::size_t crushed_during_loading = 0;
};

// Narrows a bed to n pebbles with the same proportions (half widths scaled by (n/N)^(1/3)).
RunConfig scaled_bed(const RunConfig& config, std::size_t pebbles);

// Runs every bed (several at once where cores allow), writing each bed's run into out_dir/<label>.
std::vector<StudyBedResult> run_study(const StudyConfig& study, const StudyOptions& options, const std::string& out_dir);

}  // namespace pebbledem::scenario
