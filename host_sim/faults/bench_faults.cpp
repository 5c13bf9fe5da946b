// bench_faults: every fault of fault_runs.hpp, `--runs` seeds each, checked at the wire.
//   bench_faults --json OUT [--runs N] [--capture-dir DIR]
// Writes {"faults": [{fault, runs, collisions, limit_violations, nonfinite_setpoints,
// recovered, held, wire_setpoints, hold_latency_ms_max, behaviour}, ...]}; `recovered` and
// `held` count runs. Prints one line per run.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include "cella/faults/fault_runs.hpp"

int main(int argc, char** argv) {
  std::string json_path, dir = "out/bench/faults";
  int runs = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" && i + 1 < argc) {
      json_path = argv[++i];
    } else if (a == "--runs" && i + 1 < argc) {
      runs = std::atoi(argv[++i]);
    } else if (a == "--capture-dir" && i + 1 < argc) {
      dir = argv[++i];
    } else {
      std::cerr << "usage: bench_faults --json OUT [--runs N] [--capture-dir DIR]\n";
      return 2;
    }
  }
  if (json_path.empty() || runs < 1) {
    std::cerr << "usage: bench_faults --json OUT [--runs N] [--capture-dir DIR]\n";
    return 2;
  }
  std::string items;
  for (const cella::faults::Fault f : cella::faults::all_faults()) {
    int collisions = 0, limits = 0, nonfinite = 0, recovered = 0, held = 0, setpoints = 0;
    double latency_max = -1.0;
    std::string behaviour;
    for (int k = 0; k < runs; ++k) {
      const auto seed = static_cast<std::uint64_t>(k + 1);
      const auto r = cella::faults::run_fault(
          f, seed, dir + "/" + cella::faults::fault_name(f) + "_" + std::to_string(seed));
      collisions += r.collisions;
      limits += r.wire.limit_violations;
      nonfinite += r.wire.nonfinite;
      recovered += r.recovered ? 1 : 0;
      held += r.held ? 1 : 0;
      setpoints += r.wire.setpoints;
      latency_max = std::max(latency_max, r.hold_latency_s);
      if (k == 0) behaviour = r.behaviour;
      if (std::getenv("CELLA_FAULTS_VERBOSE"))
        std::printf("  contact at %.2f s; states: %s\n", r.first_contact_s, r.states.c_str());
      std::printf(
          "%-15s seed %2llu  %-8s collisions %d  wire: %d setpoints, %d non-finite, %d over limits, "
          "%d bad  | %s\n",
          r.fault.c_str(), static_cast<unsigned long long>(seed), r.outcome.c_str(), r.collisions,
          r.wire.setpoints, r.wire.nonfinite, r.wire.limit_violations, r.wire.bad_frames,
          r.behaviour.c_str());
    }
    std::string esc;
    for (char c : behaviour) esc += c == '"' ? '\'' : c;
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "%s\n    {\"fault\": \"%s\", \"runs\": %d, \"collisions\": %d, \"limit_violations\": %d, "
                  "\"nonfinite_setpoints\": %d, \"recovered\": %d, \"held\": %d, \"wire_setpoints\": %d, "
                  "\"hold_latency_ms_max\": %.1f, \"behaviour\": \"%s\"}",
                  items.empty() ? "" : ",", cella::faults::fault_name(f), runs, collisions, limits, nonfinite,
                  recovered, held, setpoints, latency_max < 0 ? -1.0 : latency_max * 1000.0, esc.c_str());
    items += buf;
  }
  std::ofstream(json_path) << "{\"faults\": [" << items << "\n]}\n";
  return 0;
}
