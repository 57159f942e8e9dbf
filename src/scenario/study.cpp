#include "scenario/study.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>

#include <fmt/format.h>

#include "io/atomic_file.h"
#include "io/compression_outputs.h"
#include "io/config_reader.h"
#include "io/packing_csv.h"
#include "scenario/compression.h"
#include "scenario/packing.h"
#include "scenario/pebble_properties.h"

namespace pebbledem::scenario {
namespace fs = std::filesystem;

RunConfig scaled_bed(const RunConfig& config, std::size_t pebbles) {
  RunConfig c = config;
  const double factor = std::cbrt(static_cast<double>(pebbles) / static_cast<double>(config.bed.n_pebbles));
  c.bed.n_pebbles = pebbles;
  c.bed.half_width_x_m *= factor;
  c.bed.half_width_y_m *= factor;
  return c;
}

namespace {

// The packing depends on these alone (E and friction act only after the frictionless compaction).
std::string packing_key(const RunConfig& c) {
  return fmt::format("{}|{}|{}|{}|{}|{}|{}|{}|{}|{}", c.bed.n_pebbles, c.bed.radius_m, static_cast<int>(c.bed.radius_distribution),
                     c.bed.radius_sigma_m, c.bed.half_width_x_m, c.bed.half_width_y_m, c.bed.periodic_x, c.pack.seed,
                     static_cast<int>(c.pack.method), c.pack.target_packing_fraction);
}

std::string describe_parameters(const RunConfig& c) {
  const bool distributed = c.modulus.distribution != ModulusDistribution::constant;
  return fmt::format("{}, {}, mu = {:.2g}", distributed ? "E distributed" : fmt::format("E = {:.3g} GPa", c.modulus.E_Pa / 1e9),
                     c.bed.radius_distribution == RadiusDistribution::gaussian ? "R Gaussian" : "R constant", c.contact.friction);
}

// Captures the contacts at peak for the crush prediction, and forwards everything to the files.
class StudyObserver : public CompressionObserver {
 public:
  explicit StudyObserver(io::CompressionFiles& files) : files_(files) {}
  void on_sample(const CompressionSample& s) override {
    files_.on_sample(s);
    if (s.phase == "loading" || s.phase == "unloading") curve.emplace_back(s.strain, s.bed.platen_stress_Pa);
  }
  void on_peak(const dem::Simulation& sim, const CompressionSample& s) override {
    files_.on_peak(sim, s);
    contacts = analysis::touching_contacts(sim);
  }
  void on_snapshot(const dem::Simulation& sim, std::size_t index) override { files_.on_snapshot(sim, index); }
  std::vector<analysis::ContactRecord> contacts;
  std::vector<std::pair<double, double>> curve;

 private:
  io::CompressionFiles& files_;
};

}  // namespace

std::vector<StudyBedResult> run_study(const StudyConfig& study, const StudyOptions& options, const std::string& out_dir) {
  struct Job {
    const StudyBed* bed;
    RunConfig config;
    std::string folder;
    std::size_t replicate;
  };
  std::vector<Job> jobs;
  for (const auto& bed : study.beds) {
    if (!options.only_beds.empty() && std::find(options.only_beds.begin(), options.only_beds.end(), bed.label) == options.only_beds.end())
      continue;
    for (std::size_t r = 0; r < std::max<std::size_t>(1, study.replicates); ++r) {
      RunConfig c = bed.config;
      const std::size_t n = options.pebbles_override ? options.pebbles_override : options.quick ? study.quick_pebbles : 0;
      if (n) c = scaled_bed(c, n);
      c.pack.seed += r;
      c.strength.draws = study.draws;
      c.output.vtu_snapshots = std::min<std::size_t>(c.output.vtu_snapshots, 3);
      const std::string folder = study.replicates > 1 ? fmt::format("{}_seed{}", bed.label, c.pack.seed) : bed.label;
      jobs.push_back({&bed, c, folder, r});
    }
  }

  // Packings first (one per distinct packing), then the runs; both spread over the cores, one
  // pebble bed per thread (each run is itself deterministic, whatever the thread count).
  std::map<std::string, std::size_t> packing_of;
  std::vector<const Job*> packing_jobs;
  for (const auto& job : jobs) {
    const auto key = packing_key(job.config);
    if (!packing_of.count(key)) packing_of[key] = packing_jobs.size(), packing_jobs.push_back(&job);
  }
  const int cores = omp_get_max_threads();
  const int parallel_beds = static_cast<int>(study.jobs ? study.jobs : static_cast<std::size_t>(cores));
  std::vector<std::unique_ptr<PackResult>> packings(packing_jobs.size());
  fs::create_directories(fs::path(out_dir) / "packings");
#pragma omp parallel for schedule(dynamic) num_threads(std::min<int>(parallel_beds, static_cast<int>(packing_jobs.size())))
  for (std::size_t p = 0; p < packing_jobs.size(); ++p) {
    const Job& job = *packing_jobs[p];
    ProgressReporter progress(fmt::format("pack {}", job.folder), options.quiet, 5.0);
    packings[p] = std::make_unique<PackResult>(pack_bed(job.config, progress));
    io::write_packing_csv(fs::path(out_dir) / "packings" / fmt::format("packing_{}.csv", p), packings[p]->particles);
  }

  std::vector<StudyBedResult> results(jobs.size());
#pragma omp parallel for schedule(dynamic) num_threads(std::min<int>(parallel_beds, static_cast<int>(jobs.size())))
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const Job& job = jobs[j];
    const RunConfig& c = job.config;
    const PackResult& packed = *packings[packing_of.at(packing_key(c))];
    // The shared packing's geometry, with this bed's own moduli (drawn with its seed) and W.
    dem::ParticleStore particles = packed.particles;
    stats::RandomStream modulus_stream(c.pack.seed, 3), strength_stream(c.pack.seed, 4);
    const ModulusAssignment moduli = assign_moduli(c, particles.size(), modulus_stream);
    const stats::Weibull strength = strength_distribution(c.strength, c.material.preset);
    for (std::size_t i = 0; i < particles.size(); ++i) {
      particles.youngs_modulus[i] = moduli.E_Pa[i];
      particles.crush_energy[i] = strength.sample(strength_stream);
      particles.refresh_derived(i);
    }
    const fs::path folder = fs::path(out_dir) / job.folder;
    io::prepare_output_dir(folder, true);
    io::write_packing_csv(folder / "packing.csv", particles);
    auto setup = make_compression(c, std::move(particles));
    io::CompressionFiles files(folder, c.output.vtu_snapshots > 0);
    StudyObserver observer(files);
    ProgressReporter progress(fmt::format("run {}", job.folder), options.quiet, 5.0);
    const auto result = run_compression(setup, c, observer, progress);
    nlohmann::json summary;
    summary["bed"] = job.bed->label;
    summary["config"] = io::describe_config(c);
    summary["seed"] = c.pack.seed;
    summary["moduli"] = moduli.description;
    summary["packing_fraction_bulk"] = packed.packing_fraction_bulk;
    files.finish(setup.simulation, result, summary);

    StudyBedResult& r = results[j];
    r.label = job.bed->label;
    r.set = job.bed->set;
    r.parameters = describe_parameters(c);
    r.folder = job.folder;
    r.seed = c.pack.seed;
    r.pebbles = setup.simulation.particles().size();
    r.packing_fraction_bulk = packed.packing_fraction_bulk;
    r.bed_height_m = result.bed_height_at_seating_m;
    r.strain_at_peak = result.strain_at_peak;
    r.residual_strain = result.residual_strain;
    r.mean_contact_force_N = result.peak.bed.mean_contact_force_N;
    r.max_contact_force_N = result.peak.bed.max_contact_force_N;
    r.realised_mean_E_Pa = moduli.realised_mean_Pa;
    r.truncated_mass = moduli.truncated_mass;
    r.max_inertial_number = result.max_inertial_number;
    const auto convention = c.strength.lab_energy_per_contact == "half" ? physics::LabEnergyPerContact::half
                                                                        : physics::LabEnergyPerContact::total;
    r.crush = analysis::predict_crushing(observer.contacts, packed.particles.size(), strength, convention, study.draws,
                                         c.pack.seed);
    r.paper_crushed_percent = job.bed->paper_crushed_percent;
    for (const auto& contact : observer.contacts)
      if (contact.j >= 0) r.contact_forces_N.push_back(contact.normal_force_N);
    r.stress_strain = std::move(observer.curve);
    r.wall_time_s = result.wall_time_s;
    r.steps = result.steps;
    r.crushed_during_loading = result.crushed_pebbles;
  }
  return results;
}

}  // namespace pebbledem::scenario
