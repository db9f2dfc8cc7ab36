// The partrans command line, three subcommands over the application layer (src/app/):
//   partrans run CASE.toml [--output DIR] [--set KEY=VALUE ...] [--threads N]
//                                        a case file to its outputs (run_case.hpp)
//   partrans verify [--quick] [--out DIR] [--no-plots] [--threads N]
//                                        the accuracy benchmark against exact solutions (verify.hpp)
//   partrans inspect FILE... [--array NAME] [--json] [...]
//                                        what velocity files hold and how divergent they are (inspect.hpp)
// Exit status: 0 on success, 2 on bad input (case file, data files, options) or out of
// memory, 130 when interrupted (SIGINT, SIGTERM: the files written so far are complete),
// 1 otherwise.
#include <csignal>
#include <cstdio>
#include <exception>
#include <limits>
#include <new>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "partrans/app/case_config.hpp"
#include "partrans/app/run_case.hpp"
#include "partrans/app/inspect.hpp"
#include "partrans/app/verify.hpp"
#include "partrans/core/error.hpp"

namespace {

volatile std::sig_atomic_t interrupted = 0;
extern "C" void on_signal(int) { interrupted = 1; }

/// Bad input is reported on one line: messages quoted from libraries may hold line breaks.
int report(const char* kind, const std::exception& e, int status) {
  std::string text = e.what();
  for (char& ch : text)
    if (ch == '\n' || ch == '\r') ch = ' ';
  fmt::print(stderr, "partrans: {}: {}\n", kind, text);
  return status;
}

/// A check that an option's value is an integer in [lo, hi]; `expected` says so in words.
CLI::Validator integer_in(long lo, long hi, const std::string& expected) {
  return CLI::Validator(
      [=](std::string& v) -> std::string {
        long n = 0;
        if (!CLI::detail::lexical_cast(v, n) || n < lo || n > hi) return "expected " + expected + ", got " + v;
        return {};
      },
      expected);
}

}  // namespace

#ifndef PARTRANS_VERSION
#define PARTRANS_VERSION "unknown"
#endif

int main(int argc, char** argv) {
  CLI::App app{"partrans: transport of a passive tracer by particles in a given velocity field,\n"
               "with the corrections for fields that are not divergence-free (rsf, relax)."};
  app.set_version_flag("--version", std::string("partrans ") + PARTRANS_VERSION);
  app.require_subcommand(1);

  std::string case_file, output;
  int threads = 0;
  // 1 to 1024: more threads than that would only exhaust the process's stacks.
  const CLI::Validator thread_count = integer_in(1, 1024, "a thread count from 1 to 1024");
  CLI::App* run = app.add_subcommand("run", "Run a case file and write its outputs");
  run->add_option("case", case_file, "Case file (TOML), see docs/case-file.md")->required();
  run->add_option("-o,--output", output, "Output folder (default: the case's output.directory)");
  std::vector<std::string> overrides;
  run->add_option("-s,--set", overrides,
                  "KEY=VALUE replacing a case-file setting, e.g. reconstruction.method=rsf (repeatable; VALUE is TOML, "
                  "or a string)");
  run->add_option("-t,--threads", threads, "OpenMP threads (default: all cores)")->check(thread_count);

  bool quick = false;
  std::string verify_out = "verify";
  bool no_plots = false;
  CLI::App* verify = app.add_subcommand("verify", "Run the accuracy benchmark against exact solutions");
  verify->add_flag("--quick", quick, "A subset that runs in under a minute on 2 cores");
  verify->add_option("--out", verify_out, "Output folder (default: verify)");
  verify->add_option("-t,--threads", threads, "OpenMP threads (default: all cores)")->check(thread_count);
  verify->add_flag("--no-plots", no_plots, "Do not run the plotting script");

  partrans::app::InspectOptions inspect_options;
  CLI::App* inspect = app.add_subcommand("inspect", "Report what velocity files hold and how divergent they are");
  inspect->add_option("files", inspect_options.files, "Velocity files (VTK, OpenFOAM case, NetCDF, PIV export)")->required();
  inspect->add_flag("--json", inspect_options.json, "Print the report as JSON (keys in docs/inspect.md)");
  inspect->add_option("--write-divergence", inspect_options.write_divergence,
                      "Write divergence, vorticity and speed at cell centres of the first file (.vti or .vtr)");
  inspect->add_option("--format", inspect_options.read.format, "Format when the extension is ambiguous (default auto)");
  inspect_options.read.array.clear();  // chosen from each file unless given
  inspect->add_option("--array", inspect_options.read.array,
                      "VTK point array or OpenFOAM field (default: U where present, else the only vector array)");
  inspect->add_option("--resample-shape", inspect_options.read.resample_shape,
                      "Nodes per axis for resampling unstructured meshes, NX,NY[,NZ] (default: from the mesh)")
      ->delimiter(',')
      ->check(integer_in(2, std::numeric_limits<long>::max(), "at least 2 nodes per axis"));
  inspect->add_option("--dimension", inspect_options.read.dimension, "2 or 3 (default: detected)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    if (run->parsed()) {
      const auto config = partrans::app::read_case_file(case_file, overrides);
      std::signal(SIGINT, on_signal);
      std::signal(SIGTERM, on_signal);
      partrans::app::run_case(config, {output, threads, false, &interrupted});
    }
    if (inspect->parsed()) partrans::app::run_inspect(inspect_options);
    if (verify->parsed()) partrans::app::run_verify({quick, verify_out, threads, !no_plots, false});
    return 0;
  } catch (const partrans::app::Interrupted& i) {
    fmt::print(stderr, "\npartrans: interrupted after step {} (t = {}); the files written so far are complete\n",
               i.step, i.time);
    return 130;
  } catch (const partrans::ConfigError& e) {
    return report("error", e, 2);
  } catch (const partrans::InputError& e) {
    return report("error", e, 2);
  } catch (const partrans::IoError& e) {
    return report("error", e, 2);
  } catch (const std::bad_alloc&) {
    // Sizes a case asks for (particles, grids, inflow points) that the machine cannot hold.
    fmt::print(stderr, "partrans: error: not enough memory for this case; reduce its particle count or grid sizes\n");
    return 2;
  } catch (const std::exception& e) {
    return report("internal error", e, 1);
  }
}
