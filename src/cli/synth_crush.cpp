// `pebbledem synth-crush --n 40 --kappa-weibull SHAPE,SCALE ... --out FILE`: realistic synthetic
// crush tests (run-in, noise, abrupt drop, rubble) drawn from given distributions, in the long
// format that `pebbledem fit` reads; --truth writes the values behind each curve.
#include <filesystem>
#include <iostream>

#include <fmt/format.h>

#include "cli/command_registry.h"
#include "common/error.h"
#include "crushtest/synthetic_curves.h"
#include "io/atomic_file.h"

namespace pebbledem::cli {
namespace {
namespace fs = std::filesystem;
using crushtest::SyntheticSettings;

struct SynthOptions {
  int count = SyntheticSettings{}.count;
  std::vector<double> kappa_weibull{SyntheticSettings{}.kappa.shape, SyntheticSettings{}.kappa.scale};
  std::vector<double> energy_weibull_mJ{SyntheticSettings{}.strain_energy_J.shape, SyntheticSettings{}.strain_energy_J.scale * 1e3};
  std::vector<double> diameter_mm{SyntheticSettings{}.diameter_mean_m * 1e3, SyntheticSettings{}.diameter_sd_m * 1e3};
  std::string material = "li4sio4";
  std::optional<double> E_bulk_GPa, nu, anvil_E_GPa, anvil_nu;
  double noise = SyntheticSettings{}.noise_fraction;
  int points = SyntheticSettings{}.points_to_crush;
  double run_in = SyntheticSettings{}.run_in_fraction;
  double preload_N = SyntheticSettings{}.preload_N;
  double drop_probability = SyntheticSettings{}.drop_probability;
  std::uint64_t seed = SyntheticSettings{}.seed;
  std::string out;
  std::string truth;
  bool force = false;
};

void refuse_existing(const std::string& path, bool force) {
  std::error_code ec;
  if (!path.empty() && fs::exists(path, ec) && !force) throw InputError(path + ": exists; choose another name or pass --force");
}

int run_synth(const SynthOptions& o) {
  SyntheticSettings s;
  const auto preset = physics::find_material(o.material);
  if (!preset) throw InputError("--material '" + o.material + "': unknown; presets are li4sio4, li2tio3");
  s.material = *preset;
  if (o.E_bulk_GPa) s.material.E_bulk_Pa = *o.E_bulk_GPa * 1e9;
  if (o.nu) s.material.poisson_ratio = *o.nu;
  if (o.anvil_E_GPa) s.anvil.E_Pa = *o.anvil_E_GPa * 1e9;
  if (o.anvil_nu) s.anvil.poisson_ratio = *o.anvil_nu;
  s.count = o.count;
  s.kappa = {o.kappa_weibull[0], o.kappa_weibull[1]};
  s.strain_energy_J = {o.energy_weibull_mJ[0], o.energy_weibull_mJ[1] * 1e-3};
  s.diameter_mean_m = o.diameter_mm[0] * 1e-3;
  s.diameter_sd_m = o.diameter_mm[1] * 1e-3;
  s.noise_fraction = o.noise;
  s.points_to_crush = o.points;
  s.run_in_fraction = o.run_in;
  s.preload_N = o.preload_N;
  s.drop_probability = o.drop_probability;
  s.seed = o.seed;
  refuse_existing(o.out, o.force);
  refuse_existing(o.truth, o.force);

  std::vector<crushtest::SyntheticPebble> batch;
  try {
    batch = crushtest::make_synthetic_batch(s);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  const fs::path out(o.out);
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  io::write_file_atomically(out, crushtest::synthetic_long_csv(batch));
  if (!o.truth.empty()) io::write_file_atomically(o.truth, crushtest::synthetic_truth_csv(batch));
  std::size_t samples = 0;
  for (const auto& p : batch) samples += p.curve.size();
  std::cout << fmt::format("pebbledem synth-crush: {} pebbles, {} samples, {} (E_bulk {:g} GPa, nu {:g}), anvil E {:g} GPa, nu {:g}\n",
                           batch.size(), samples, s.material.name, s.material.E_bulk_Pa * 1e-9, s.material.poisson_ratio,
                           s.anvil.E_Pa * 1e-9, s.anvil.poisson_ratio)
            << fmt::format("kappa ~ Weibull({:g}, {:g}); strain energy ~ Weibull({:g}, {:g} mJ); diameter {:g} +- {:g} mm; noise {:g} % of "
                           "the crush force; seed {}\n",
                           s.kappa.shape, s.kappa.scale, s.strain_energy_J.shape, s.strain_energy_J.scale * 1e3, o.diameter_mm[0],
                           o.diameter_mm[1], 100 * s.noise_fraction, s.seed)
            << "wrote " << o.out << (o.truth.empty() ? "" : " and " + o.truth) << "\n";
  return 0;
}

const CommandRegistration synth_crush_registration{
    {"synth-crush", 20,
     [](CLI::App& command) -> std::function<int()> {
       auto o = std::make_shared<SynthOptions>();
       command.add_option("--n", o->count, "Number of pebbles")->capture_default_str()->check(CLI::Range(1, 100000));
       command.add_option("--kappa-weibull", o->kappa_weibull, "Weibull SHAPE,SCALE of kappa = E_pebble / E_bulk")
           ->delimiter(',')->expected(2)->capture_default_str()->check(CLI::PositiveNumber);
       command.add_option("--energy-weibull-mJ", o->energy_weibull_mJ, "Weibull SHAPE,SCALE of the strain energy to crush (mJ)")
           ->delimiter(',')->expected(2)->capture_default_str()->check(CLI::PositiveNumber);
       command.add_option("--diameter-mm", o->diameter_mm, "Pebble diameter MEAN,SD (mm), normal")
           ->delimiter(',')->expected(2)->capture_default_str()->check(CLI::NonNegativeNumber);
       command.add_option("--material", o->material, "Material preset (E_bulk, nu)")->capture_default_str();
       command.add_option("--E-bulk-GPa", o->E_bulk_GPa, "Override the preset's bulk modulus")->check(CLI::PositiveNumber);
       command.add_option("--nu", o->nu, "Override the preset's Poisson ratio")->check(CLI::Range(0.0, 0.4999));
       command.add_option("--anvil-E-GPa", o->anvil_E_GPa, "Anvil Young's modulus (default 210, hardened steel)")->check(CLI::PositiveNumber);
       command.add_option("--anvil-nu", o->anvil_nu, "Anvil Poisson ratio (default 0.30)")->check(CLI::Range(0.0, 0.4999));
       command.add_option("--noise", o->noise, "Force noise sd as a fraction of each pebble's crush force")
           ->capture_default_str()->check(CLI::Range(0.0, 1.0));
       command.add_option("--points", o->points, "Samples from the contact to the crush")->capture_default_str()->check(CLI::Range(10, 1000000));
       command.add_option("--run-in", o->run_in, "Run-in travel before contact, as a fraction of the crush travel")
           ->capture_default_str()->check(CLI::Range(0.0, 100.0));
       command.add_option("--preload-N", o->preload_N, "Start the record in contact under this force (no run-in)")
           ->capture_default_str()->check(CLI::NonNegativeNumber);
       command.add_option("--drop-probability", o->drop_probability,
                          "Fraction of records that show the drop and rubble (the others end at the peak)")
           ->capture_default_str()->check(CLI::Range(0.0, 1.0));
       command.add_option("--seed", o->seed, "Random seed")->capture_default_str();
       command.add_option("--out", o->out, "Output CSV (long format)")->required();
       command.add_option("--truth", o->truth, "Also write the true kappa, E, W, ... of each pebble to this CSV");
       command.add_flag("--force", o->force, "Overwrite existing files");
       return [o] { return run_synth(*o); };
     },
     "Make synthetic single-pebble crush tests from given distributions"}};

}  // namespace
}  // namespace pebbledem::cli
