// bench_targets: the Cortex-M4 firmware's budgets, measured on the real image.
//   bench_targets --json OUT [--no-build]
// Builds build/cortex-m4's cella_firmware (configuring the preset if needed; --no-build only
// locates it) and fails clearly if that is impossible. Then:
//   text_bytes, data_bytes, bss_bytes   arm-none-eabi-size of the image
//   stack_bytes_max                     the firmware paints its stack at start-up and reports
//                                       the high-water mark after the flight (UART1 SUMMARY)
//   instructions_per_step_p50 / _max    one planning step (UavNavigator::update) of the built-in
//                                       wall flight on QEMU mps2-an386 under -icount shift=0:
//                                       SysTick counts x 40 (1 instruction per ns, 25 MHz clock)
//   worst_step                          which step was the worst: its index, plan mode, nodes
//                                       evaluated and map queries, and the planner's compile-time
//                                       node bound (CellSearch::kMaxNodesPerStep)
//   cortex_m7                           the same flight's step figures on mps2-an500, when
//                                       build/cortex-m7 has the image (it is not built here)
// and writes {"targets": {...}} with the goals (RAM = data + bss + stack <= 128 KiB, flash =
// text + data <= 256 KiB, a planning step <= 50 000 instructions) and whether each is met.
// Ends with one "goal missed: ..." line per goal missed (a flight that does not arrive is one:
// its step figures would not be the wall flight's), or "every goal met". Exit status 0 either
// way; 1 when it cannot measure (no toolchain, image, QEMU or SUMMARY line).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#ifndef CELLA_SOURCE_DIR
#error "CELLA_SOURCE_DIR must name the checkout"
#endif

namespace {

const std::string kSource = CELLA_SOURCE_DIR;
// The M4 image's goals.
constexpr long kRamGoal = 128 * 1024;
constexpr long kFlashGoal = 256 * 1024;
constexpr long kStepGoal = 50000;                  // instructions, the worst planning step
constexpr long kInstructionsPerCount = 1000 / 25;  // -icount shift=0: 1000 per us; SysTick: 25 per us

[[noreturn]] void fail(const std::string& why) {
  std::fprintf(stderr, "bench_targets: %s\n", why.c_str());
  std::exit(1);
}

int run(const std::string& cmd) {
  std::fprintf(stderr, "bench_targets: %s\n", cmd.c_str());
  return std::system(cmd.c_str());
}

std::string capture(const std::string& cmd) {
  std::string out;
  if (std::FILE* p = popen(cmd.c_str(), "r")) {
    char buf[512];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    if (pclose(p) != 0) out.clear();
  }
  return out;
}

bool exists(const std::string& path) {
  return std::ifstream(path).good();
}

// A numeric `key=` of the firmware's SUMMARY line; fails when absent.
long summary_number(const std::string& summary, const std::string& key, int base = 10) {
  const std::size_t at = summary.find(" " + key + "=");
  if (at == std::string::npos) fail("the firmware's SUMMARY has no " + key + ": " + summary);
  return std::strtol(summary.c_str() + at + key.size() + 2, nullptr, base);
}

}  // namespace

int main(int argc, char** argv) {
  std::string json_path;
  bool build = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" && i + 1 < argc) {
      json_path = argv[++i];
    } else if (a == "--no-build") {
      build = false;
    } else {
      fail("usage: bench_targets --json OUT [--no-build]");
    }
  }
  if (json_path.empty()) fail("usage: bench_targets --json OUT [--no-build]");

  const std::string build_dir = kSource + "/build/cortex-m4";
  const std::string elf = build_dir + "/bin/cella_firmware.elf";
  if (build) {
    const std::string cd = "cd '" + kSource + "' && ";
    if (!exists(build_dir + "/CMakeCache.txt") && run(cd + "cmake --preset cortex-m4 >/dev/null") != 0)
      fail(
          "cannot configure the cortex-m4 preset (cmake --preset cortex-m4); is the ARM toolchain "
          "installed? (toolchain/install-deps)");
    if (run(cd + "cmake --build --preset cortex-m4 --target cella_firmware >/dev/null") != 0)
      fail("cannot build the M4 image (cmake --build --preset cortex-m4 --target cella_firmware)");
  }
  if (!exists(elf)) fail(elf + " is missing: build it with `make cortex-m4` (or run without --no-build)");

  // Sizes: Berkeley format, second line "text data bss dec hex filename".
  std::istringstream size(capture("arm-none-eabi-size '" + elf + "' | tail -n 1"));
  long text = -1, data = -1, bss = -1;
  size >> text >> data >> bss;
  if (text < 0 || data < 0 || bss < 0) fail("arm-none-eabi-size could not read " + elf);

  // One flight on the M4 board.
  const std::string out_dir = kSource + "/out/bench/targets-cortex-m4";
  if (run("'" + kSource + "/port/cortex_m/firmware/run-qemu' mps2-an386 '" + elf + "' '" + out_dir +
          "' >/dev/null") != 0)
    fail("the M4 image failed on QEMU; see " + out_dir + "/uart1.txt");
  std::ifstream uart1(out_dir + "/uart1.txt");
  std::string line, summary;
  while (std::getline(uart1, line))
    if (line.rfind("SUMMARY ", 0) == 0) summary = line;
  if (summary.empty()) fail("no SUMMARY line in " + out_dir + "/uart1.txt");

  const long stack = summary_number(summary, "stack_bytes_max");
  const long p50 = summary_number(summary, "plan_counts_p50") * kInstructionsPerCount;
  const long max = summary_number(summary, "plan_counts_max") * kInstructionsPerCount;
  const long sense_p50 = summary_number(summary, "sense_counts_p50") * kInstructionsPerCount;
  const long sense_max = summary_number(summary, "sense_counts_max") * kInstructionsPerCount;
  const long worst_step = summary_number(summary, "plan_worst_step");
  const long worst_mode = summary_number(summary, "plan_worst_mode");
  const long worst_nodes = summary_number(summary, "plan_worst_nodes");
  const long worst_queries = summary_number(summary, "plan_worst_queries");
  const long nodes_bound = summary_number(summary, "plan_nodes_bound");
  const char* const kModes[] = {"fast", "avoid", "escape", "arrived", "no_path"};
  const char* worst_mode_name = worst_mode >= 0 && worst_mode <= 4 ? kModes[worst_mode] : "?";
  const long steps = summary_number(summary, "steps");
  const bool arrived = summary_number(summary, "arrived") == 1;
  const long hash = summary_number(summary, "hash", 16);
  char hash_hex[16];
  std::snprintf(hash_hex, sizeof hash_hex, "0x%08lx", static_cast<unsigned long>(hash));
  // The M7 (mps2-an500), only when its image is already built.
  std::string m7_json;
  const std::string m7_elf = kSource + "/build/cortex-m7/bin/cella_firmware.elf";
  if (exists(m7_elf)) {
    const std::string m7_dir = kSource + "/out/bench/targets-cortex-m7";
    if (run("'" + kSource + "/port/cortex_m/firmware/run-qemu' mps2-an500 '" + m7_elf + "' '" + m7_dir +
            "' >/dev/null") != 0)
      fail("the M7 image failed on QEMU; see " + m7_dir + "/uart1.txt");
    std::ifstream m7_uart1(m7_dir + "/uart1.txt");
    std::string m7_summary;
    while (std::getline(m7_uart1, line))
      if (line.rfind("SUMMARY ", 0) == 0) m7_summary = line;
    if (m7_summary.empty()) fail("no SUMMARY line in " + m7_dir + "/uart1.txt");
    std::ostringstream m7;
    m7 << ",\n    \"cortex_m7\": {\"board\": \"mps2-an500 (Cortex-M7), QEMU -icount shift=0\", "
       << "\"instructions_per_step_p50\": "
       << summary_number(m7_summary, "plan_counts_p50") * kInstructionsPerCount
       << ", \"instructions_per_step_max\": "
       << summary_number(m7_summary, "plan_counts_max") * kInstructionsPerCount
       << ", \"stack_bytes_max\": " << summary_number(m7_summary, "stack_bytes_max")
       << ", \"steps\": " << summary_number(m7_summary, "steps") << "}";
    m7_json = m7.str();
  }
  const long ram = data + bss + stack;
  const long flash = text + data;

  std::ofstream js(json_path);
  js << "{\n  \"targets\": {\n"
     << "    \"image\": \"cella_firmware\",\n"
     << "    \"board\": \"mps2-an386 (Cortex-M4F), QEMU -icount shift=0\",\n"
     << "    \"text_bytes\": " << text << ",\n"
     << "    \"data_bytes\": " << data << ",\n"
     << "    \"bss_bytes\": " << bss << ",\n"
     << "    \"stack_bytes_max\": " << stack << ",\n"
     << "    \"ram_bytes\": " << ram << ",\n"
     << "    \"flash_bytes\": " << flash << ",\n"
     << "    \"instructions_per_step_p50\": " << p50 << ",\n"
     << "    \"instructions_per_step_max\": " << max << ",\n"
     << "    \"map_update_instructions_p50\": " << sense_p50 << ",\n"
     << "    \"map_update_instructions_max\": " << sense_max << ",\n"
     << "    \"instruction_resolution\": " << kInstructionsPerCount << ",\n"
     << "    \"worst_step\": {\"index\": " << worst_step << ", \"mode\": \"" << worst_mode_name
     << "\", \"nodes_evaluated\": " << worst_nodes << ", \"map_queries\": " << worst_queries
     << ", \"nodes_bound\": " << nodes_bound << "},\n"
     << "    \"steps\": " << steps << ",\n"
     << "    \"arrived\": " << (arrived ? "true" : "false") << ",\n"
     << "    \"setpoint_hash\": \"" << hash_hex << "\",\n"
     << "    \"goals\": {\"ram_bytes\": " << kRamGoal << ", \"flash_bytes\": " << kFlashGoal
     << ", \"instructions_per_step\": " << kStepGoal << "},\n"
     << "    \"meets\": {\"ram\": " << (ram <= kRamGoal ? "true" : "false")
     << ", \"flash\": " << (flash <= kFlashGoal ? "true" : "false")
     << ", \"instructions_per_step\": " << (max <= kStepGoal ? "true" : "false") << "}" << m7_json << "\n"
     << "  }\n}\n";
  if (!js) fail("cannot write " + json_path);
  std::printf(
      "bench_targets: M4 flash %ld B (text %ld + data %ld), RAM %ld B (data %ld + bss %ld + stack %ld), "
      "planning step p50 %ld / max %ld instructions (goal %ld; worst: step %ld, %s, %ld nodes of %ld, %ld "
      "queries), map update p50 %ld / max %ld\n",
      flash, text, data, ram, data, bss, stack, p50, max, kStepGoal, worst_step, worst_mode_name, worst_nodes,
      nodes_bound, worst_queries, sense_p50, sense_max);
  int missed = 0;
  auto miss = [&missed](const std::string& what) {
    std::printf("goal missed: %s\n", what.c_str());
    ++missed;
  };
  if (ram > kRamGoal) miss("M4 RAM " + std::to_string(ram) + " B > " + std::to_string(kRamGoal) + " B");
  if (flash > kFlashGoal)
    miss("M4 flash " + std::to_string(flash) + " B > " + std::to_string(kFlashGoal) + " B");
  if (max > kStepGoal)
    miss("M4 planning step max " + std::to_string(max) + " > " + std::to_string(kStepGoal) + " instructions");
  if (!arrived) miss("the M4 wall flight did not arrive (" + std::to_string(steps) + " steps)");
  if (missed == 0) std::printf("bench_targets: every goal met\n");
  return 0;
}
