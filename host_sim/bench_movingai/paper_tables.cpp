#include "paper_tables.hpp"

namespace cella::bench {

void run_paper_tables(const std::vector<std::string>&, std::string& json, std::string& markdown) {
  json = "{\"pending\": true}";
  markdown = "### Paper tables\n\nNot run yet.\n\n";
}

}  // namespace cella::bench
