// The "Examples:" footer of every subcommand's --help, kept in one place (the subcommands that set
// their own footer — derive, modes, cache, report, bench — keep theirs). Each example runs as shown
// from the source tree (tests/cli/test_usertools_cli.cpp runs the --help of every subcommand).
#include "isd/app/commands.h"

#include <map>
#include <string>

namespace isd::cli {

void add_examples(CLI::App& app) {
  static const std::map<std::string, std::string> kExamples{
      {"rms",
       "  isd rms series_isd\n"
       "  isd rms series_isd --method simulation --duration 200 --seed 3 --json\n"
       "  isd rms passive --set k1=20000 --road B --speed 30"},
      {"hinf",
       "  isd hinf series_isd\n"
       "  isd hinf tests/networks/tmd_force.isd --from load --json"},
      {"freq",
       "  isd freq series_isd --from 0.1 --to 30 --points 200\n"
       "  isd freq series_isd --from 0.1 --to 30 --points 200 --psd --json\n"
       "  isd freq parallel_isd --from 0.5 --to 20 --points 40 --method harmonic-balance --amplitude 0.02"},
      {"simulate",
       "  isd simulate series_isd --duration 10 --csv history.csv\n"
       "  isd simulate passive --duration 5 --decimate 10 --csv - | head\n"
       "  isd simulate series_isd --duration 20 --road D --json"},
      {"sweep",
       "  isd sweep series_isd\n"
       "  isd sweep series_isd --param k3 --from 0 --to 2e6 --points 9 --json\n"
       "  isd sweep passive --param c --from 500 --to 3000 --points 6 --method covariance"},
      {"optimize",
       "  isd optimize series_isd --algorithm paper-ga --seed 1\n"
       "  isd optimize series_isd --algorithm nsga2 --json > front.json\n"
       "  isd optimize my_car.isd --algorithm paper-ga --objective \"rms(BA)\" --constraint \"rms(SWS) <= 0.01\""},
      {"calibrate", "  isd calibrate paper\n  isd calibrate paper --json"},
      {"reproduce", "  isd reproduce --out paper-out\n  isd reproduce --quick --out /tmp/paper-smoke"},
      {"codegen",
       "  isd codegen series_isd -o series_code\n"
       "  isd codegen my_car.isd -o car_code && cmake -S car_code -B car_code/build"},
      {"draw",
       "  isd draw series_isd -o series.svg\n"
       "  isd draw qc_slot --fill strut=parts/series_strut.isd -o filled.svg\n"
       "  isd draw full_car --no-values -o - > full_car.svg"},
      {"pr-check",
       "  isd pr-check --admittance \"(2*s + 3)/(s + 1)\"\n"
       "  isd pr-check parts/series_strut.isd --json"},
      {"synthesize",
       "  isd synthesize --admittance \"(s^2 + 3*s + 1)/(s^2 + s + 4)\"\n"
       "  isd synthesize --admittance \"1000 + 5000/s\" --method foster1 -o strut.isd --json"},
      {"enumerate",
       "  isd enumerate qc_slot --slot strut\n"
       "  isd enumerate qc_slot --slot strut --max-elements 4 --top 5 --json\n"
       "  isd enumerate qc_slot --slot strut --bounds inerter=1,500 --out search-out"},
  };
  for (CLI::App* sub : app.get_subcommands({})) {
    const auto it = kExamples.find(sub->get_name());
    if (it != kExamples.end() && sub->get_footer().empty()) sub->footer("Examples:\n" + it->second);
  }
}

}  // namespace isd::cli
