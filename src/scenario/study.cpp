#include "scenario/study.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <thread>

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

// Beds whose geometry and [pack] settings agree share one packing, as the paper's beds of one
// radius distribution do (E and friction act only after the frictionless compaction).
std::string packing_key(const RunConfig& c) {
  const PackConfig& p = c.pack;
  return fmt::format("{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}", c.bed.n_pebbles, c.bed.radius_m,
                     static_cast<int>(c.bed.radius_distribution), c.bed.radius_sigma_m, c.bed.half_width_x_m,
                     c.bed.half_width_y_m, c.bed.periodic_x, p.seed, static_cast<int>(p.method), p.target_packing_fraction,
                     p.insertion_expansion, p.compaction_time_s, p.jamming_stress_Pa, p.lid_speed_m_s, p.kinetic_energy_per_pebble_J,
                     p.max_relaxation_time_s, p.local_damping, p.affine_neighbor_reference);
}

std::string describe_parameters(const RunConfig& c) {
  const bool distributed = c.modulus.distribution != ModulusDistribution::constant;
  return fmt::format("{}, {}, mu = {:.2g}", distributed ? "E distributed" : fmt::format("E = {:.3g} GPa", c.modulus.E_Pa / 1e9),
                     c.bed.radius_distribution == RadiusDistribution::gaussian ? "R Gaussian" : "R constant", c.contact.friction);
}


// Runs job(i) for every i of `order` on `threads` cores: `at_once` jobs side by side with
// threads / at_once OpenMP threads each, then the last r < at_once jobs side by side with
// threads / r threads each where wide(i) (a bed's results do not depend on its thread count; the
// job splits such a bed between as many thread ranks when StudyOptions::run_split is set), so
// that no core idles through the last beds: seven beds on two cores take 3 rounds of two beds and
// one bed on both cores instead of 4 rounds. (Small beds gain nothing from a second thread: `wide`
// says which are big enough.) Each job runs on its own std::thread, which OpenMP treats as an
// initial thread with its own pool of workers: nested OpenMP teams (the first form of this
// function) are rebuilt by libgomp at every parallel region, so the last bed on two nested threads
// ran at 6.5 M particle-steps/s against 10.6 M on one (docs/performance.md). The first error is
// rethrown once all jobs have ended.
template <class Job, class Wide>
void run_jobs(const std::vector<std::size_t>& order, int threads, int at_once, Wide&& wide, Job&& job) {
  const std::size_t count = order.size();
  if (count == 0) return;
  const auto width = static_cast<std::size_t>(std::max(1, std::min(at_once, threads)));
  const std::size_t remainder = count % width;
  const std::size_t first_round = count - remainder;
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto guarded = [&](std::size_t k, int inner) {
    omp_set_num_threads(inner);  // this thread's own setting (an ICV of the initial thread)
    try {
      job(order[k]);
    } catch (...) {
      const std::lock_guard lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  };
  if (first_round > 0) {
    const int inner = std::max(1, threads / static_cast<int>(width));
    std::atomic<std::size_t> next{0};
    std::vector<std::jthread> workers;
    for (std::size_t w = 0; w < width; ++w)
      workers.emplace_back([&] {
        for (std::size_t k; (k = next.fetch_add(1)) < first_round;) guarded(k, inner);
      });
  }  // the jthreads join here
  if (remainder > 0) {
    const int inner = std::max(1, threads / static_cast<int>(remainder));
    std::vector<std::jthread> workers;
    for (std::size_t k = first_round; k < count; ++k) workers.emplace_back([&, k] { guarded(k, wide(order[k]) ? inner : 1); });
  }
  if (error) std::rethrow_exception(error);
}

// The expected cost of a bed's cycle, for the order of the jobs (longest first): pebbles times
// the strain to the peak, which grows as (stress / E)^(2/3) for Hertzian contacts.
double expected_cost(const RunConfig& c) {
  const double E = c.modulus.distribution == ModulusDistribution::constant ? c.modulus.E_Pa : c.modulus.weibull_mean_Pa;
  return static_cast<double>(c.bed.n_pebbles) * std::pow(c.load.max_stress_Pa / std::max(E, 1.0), 2.0 / 3.0);
}

}  // namespace

StudyBedObserver::StudyBedObserver(CompressionObserver& files, ContactsAtPeak contacts_at_peak)
    : files_(files), contacts_at_peak_(std::move(contacts_at_peak)) {}

void StudyBedObserver::on_sample(const CompressionSample& s) {
  files_.on_sample(s);
  if (s.phase == "loading" || s.phase == "unloading") curve.emplace_back(s.strain, s.bed.platen_stress_Pa);
}

void StudyBedObserver::on_peak(const dem::Simulation& sim, const CompressionSample& s) {
  files_.on_peak(sim, s);
  contacts = contacts_at_peak_(sim);
}

void StudyBedObserver::on_snapshot(const dem::Simulation& sim, std::size_t index) { files_.on_snapshot(sim, index); }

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
  const int threads = omp_get_max_threads();
  const int at_once = static_cast<int>(study.jobs ? study.jobs : static_cast<std::size_t>(threads));
  std::vector<std::unique_ptr<PackResult>> packings(packing_jobs.size());
  fs::create_directories(fs::path(out_dir) / "packings");
  std::vector<std::size_t> packing_order(packing_jobs.size());
  std::iota(packing_order.begin(), packing_order.end(), std::size_t{0});
  // A bed of a few thousand pebbles runs faster on two threads; below that the threads' overhead
  // eats the gain (docs/performance.md).
  const std::size_t wide_bed = options.wide_bed_pebbles;
  run_jobs(packing_order, threads, at_once, [&](std::size_t p) { return packing_jobs[p]->config.bed.n_pebbles >= wide_bed; },
           [&](std::size_t p) {
    const Job& job = *packing_jobs[p];
    ProgressReporter progress(fmt::format("pack {}", job.folder), options.quiet, 5.0);
    packings[p] = std::make_unique<PackResult>(pack_bed(job.config, progress));
    io::write_packing_csv(fs::path(out_dir) / "packings" / fmt::format("packing_{}.csv", p), packings[p]->particles);
  });

  std::vector<StudyBedResult> results(jobs.size());
  // Longest beds first, so that the short ones fill the last rounds.
  std::vector<std::size_t> order(jobs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return expected_cost(jobs[a].config) > expected_cost(jobs[b].config); });
  run_jobs(order, threads, at_once, [&](std::size_t j) { return jobs[j].config.bed.n_pebbles >= wide_bed; },
           [&](std::size_t j) {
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
    nlohmann::json summary;
    summary["bed"] = job.bed->label;
    summary["config"] = io::describe_config(c);
    summary["seed"] = c.pack.seed;
    summary["moduli"] = moduli.description;
    summary["packing_fraction_bulk"] = packed.packing_fraction_bulk;
    const std::size_t pebbles = particles.size();
    const std::string progress_label = fmt::format("run {}", job.folder);
    StudyBedCycle cycle;
    if (options.run_split && omp_get_max_threads() > 1) {
      // The last beds of an uneven round: split between ranks, not OpenMP threads on one bed.
      summary["thread_ranks"] = omp_get_max_threads();
      cycle = options.run_split(c, std::move(particles), folder, progress_label, summary, omp_get_max_threads());
    } else {
      auto setup = make_compression(c, std::move(particles));
      io::CompressionFiles files(folder, c.output.vtu_snapshots > 0);
      StudyBedObserver observer(files, [](const dem::Simulation& sim) { return analysis::touching_contacts(sim); });
      ProgressReporter progress(progress_label, options.quiet, 5.0);
      cycle.result = run_compression(setup, c, observer, progress);
      files.finish(setup.simulation, cycle.result, summary);
      cycle.curve = std::move(observer.curve);
      cycle.contacts = std::move(observer.contacts);
    }
    const CompressionResult& result = cycle.result;

    StudyBedResult& r = results[j];
    r.label = job.bed->label;
    r.set = job.bed->set;
    r.parameters = describe_parameters(c);
    r.folder = job.folder;
    r.seed = c.pack.seed;
    r.pebbles = pebbles;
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
    r.crush = analysis::predict_crushing(cycle.contacts, packed.particles.size(), strength, convention, study.draws,
                                         c.pack.seed);
    r.paper_crushed_percent = job.bed->paper_crushed_percent;
    for (const auto& contact : cycle.contacts)
      if (contact.j >= 0) r.contact_forces_N.push_back(contact.normal_force_N);
    r.stress_strain = std::move(cycle.curve);
    r.wall_time_s = result.wall_time_s;
    r.steps = result.steps;
    r.crushed_during_loading = result.crushed_pebbles;
  });
  return results;
}

}  // namespace pebbledem::scenario
