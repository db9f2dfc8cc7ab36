#pragma once
// The files of a run in its output folder: snapshots of the particles (.vtp) and of the
// reconstructed field (.vti) with their .pvd series, the probes and the ledger (.csv), the
// steady reference. Each file appears atomically (written to a temporary name and renamed).
// A run that fails takes its files back (discard); a finished one removes what an earlier
// run left under the same names (remove_earlier).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "partrans/core/error.hpp"
#include "partrans/core/integrate/mass_ledger.hpp"
#include "partrans/core/integrate/transport.hpp"
#include "partrans/core/particles/particles.hpp"
#include "partrans/core/reconstruct/reconstruction.hpp"
#include "partrans/core/reconstruct/time_average.hpp"
#include "partrans/io/atomic_file.hpp"
#include "partrans/io/vtk_writer.hpp"
#include "run_plan.hpp"

namespace partrans::app {

template <int D>
class RunOutputs {
public:
  /// Creates `folder` (and its parents) and checks that it is writable now, rather than at the
  /// first output, which may come at the end of a long run.
  RunOutputs(std::string folder, const RunPlan<D>& plan, bool particles, bool fields)
      : folder_(std::move(folder)), dir_(folder_), plan_(plan), particles_(particles), fields_(fields) {
    namespace fs = std::filesystem;
    std::error_code ec;
    existed_ = fs::exists(folder_, ec);
    fs::create_directories(folder_, ec);
    if (ec) throw IoError(fmt::format("{}: cannot create the output folder: {}", folder_, ec.message()));
    const fs::path probe = dir_ / ".partrans-write-check";
    const bool writable = static_cast<bool>(std::ofstream(probe));
    fs::remove(probe, ec);
    if (!writable) {
      if (!existed_) fs::remove(dir_, ec);
      throw IoError(fmt::format("{}: cannot write into the output folder", folder_));
    }
    if (!plan_.probes.empty()) {
      probe_csv_ = "time";
      for (std::size_t k = 0; k < plan_.probes.size(); ++k) probe_csv_ += fmt::format(",probe{}", k);
      probe_csv_ += "\n";
    }
  }

  const std::string& folder() const { return folder_; }
  /// Every file written, relative to the folder, in the order first written.
  const std::vector<std::string>& files() const { return files_; }

  /// reference.vti: the steady reference concentration on the output grid.
  void write_reference(const std::vector<double>& reference) {
    io::write_grid<D>((dir_ / "reference.vti").string(), plan_.out_grid, {{"reference_concentration", &reference, 1}});
    note("reference.vti");
  }

  /// The snapshot after `step` at time `t`: particles, the field reconstructed into `sample`
  /// (with the time average's mean so far, if any) and a row of the probes.
  void write_snapshot(std::size_t step, double t, const ParticleStore<D>& particles, const TimeAverage* average,
                      Reconstruction& sample) {
    const std::string tag = fmt::format("{:06d}", step);
    if (particles_) {
      const std::string name = "particles_" + tag + ".vtp";
      io::write_particles_vtp<D>((dir_ / name).string(), particles);
      particle_series_.add(t, name);
      particle_series_.write((dir_ / "particles.pvd").string());
      note(name), note("particles.pvd");
    }
    if (fields_) {
      reconstruct_into<D>(particles, GridTargets<D>{plan_.out_grid}, plan_.reconstruction, sample);
      const std::string name = "field_" + tag + ".vti";
      std::vector<io::NamedArray> arrays = {{"concentration", &sample.concentration, 1},
                                            {"density", &sample.density, 1}};
      // mls: the order each node got (lower where the particles could not support it).
      if (!sample.order.empty()) arrays.push_back({"order", &sample.order, 1});
      std::vector<double> mean;
      if (average && average->samples()) {
        mean = average->mean();
        arrays.push_back({"mean_concentration", &mean, 1});
      }
      io::write_grid<D>((dir_ / name).string(), plan_.out_grid, arrays);
      field_series_.add(t, name);
      field_series_.write((dir_ / "field.pvd").string());
      note(name), note("field.pvd");
    }
    if (!plan_.probes.empty()) {
      const auto rec = reconstruct<D>(particles, PointTargets<D>{plan_.probes}, plan_.reconstruction);
      probe_csv_ += fmt::format("{:.17g}", t);
      for (double v : rec.concentration) probe_csv_ += fmt::format(",{:.17g}", v);
      probe_csv_ += "\n";
      io::write_text_atomically((dir_ / "probes.csv").string(), probe_csv_);
      note("probes.csv");
    }
  }

  /// A row of the ledger after `step` (kept in memory; write_ledger writes the file).
  void add_ledger_row(std::size_t step, double t, std::size_t particles, const StepReport& r, const MassLedger& l,
                      double wall_seconds) {
    ledger_csv_ += fmt::format(
        "{},{:.17g},{},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.6e},{:.17g},{:.17g},{:.3f}\n",
        step, t, particles, r.removed, r.injected, l.initial, l.injected.value(), l.outflow.value(), l.invalid.value(),
        l.relax.value(), l.remesh.value(), l.in_domain, l.residual(), r.min_volume_ratio, r.max_volume_ratio,
        wall_seconds);
  }
  void write_ledger() {
    io::write_text_atomically((dir_ / "ledger.csv").string(), ledger_csv_);
    note("ledger.csv");
  }

  /// After a failure: removes every file this run wrote, and the folder if the run made it
  /// (only if empty: nothing else is touched).
  void discard() {
    std::error_code ec;
    for (const auto& file : files_) std::filesystem::remove(dir_ / file, ec);
    if (!existed_) std::filesystem::remove(dir_, ec);
  }

  /// After a finished run: removes the regular files of the folder that are named as a run
  /// names its outputs (field_<step>.vti, particles_<step>.vtp, their .pvd, probes.csv,
  /// reference.vti) but were not written by this one, so that a longer earlier run's
  /// snapshots do not sit beside this run's as if they were part of it. Other files are not
  /// touched. Returns the names removed, sorted.
  std::vector<std::string> remove_earlier() const {
    static const std::regex own(
        R"((field_[0-9]{6,}\.vti|particles_[0-9]{6,}\.vtp|field\.pvd|particles\.pvd|probes\.csv|reference\.vti))");
    std::vector<std::string> removed;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir_, ec)) {
      const std::string name = entry.path().filename().string();
      if (!entry.is_regular_file(ec) || !std::regex_match(name, own)) continue;
      if (std::find(files_.begin(), files_.end(), name) != files_.end()) continue;
      if (std::filesystem::remove(entry.path(), ec)) removed.push_back(name);
    }
    std::sort(removed.begin(), removed.end());
    return removed;
  }

private:
  void note(const std::string& file) {
    if (std::find(files_.begin(), files_.end(), file) == files_.end()) files_.push_back(file);
  }

  std::string folder_;
  std::filesystem::path dir_;
  const RunPlan<D>& plan_;
  bool particles_, fields_;
  bool existed_ = false;
  std::vector<std::string> files_;
  io::PvdCollection particle_series_, field_series_;
  std::string ledger_csv_ =
      "step,time,particles,removed,emitted,initial,injected,outflow,invalid,relax,remesh,in_domain,residual,"
      "min_volume_ratio,max_volume_ratio,wall_seconds\n";
  std::string probe_csv_;
};

}  // namespace partrans::app
