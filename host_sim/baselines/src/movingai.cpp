#include "cella/baselines/movingai.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace cella::baselines {

namespace {

bool fail(std::string& error, const std::string& path, int line, const std::string& what) {
  error = path + ":" + std::to_string(line) + ": " + what;
  return false;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool open(const std::string& path, std::ifstream& in, std::string& error) {
  in.open(path);
  if (!in) return fail(error, path, 0, "cannot open");
  return true;
}

void strip_cr(std::string& s) {
  if (!s.empty() && s.back() == '\r') s.pop_back();
}

}  // namespace

std::string basename_of(const std::string& path) {
  const auto slash = path.find_last_of("/\\");
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

bool read_map(const std::string& path, Grid& grid, std::string& error) {
  std::ifstream in;
  if (!open(path, in, error)) return false;
  std::string line, key;
  int width = -1, height = -1, n = 0;
  // Header: "type octile", "height H", "width W", "map" (any order before "map").
  while (std::getline(in, line)) {
    ++n;
    strip_cr(line);
    std::istringstream ls(line);
    ls >> key;
    if (key == "type") continue;
    if (key == "height")
      ls >> height;
    else if (key == "width")
      ls >> width;
    else if (key == "map")
      break;
    else
      return fail(error, path, n, "unexpected header line '" + line + "'");
  }
  if (width <= 0 || height <= 0) return fail(error, path, n, "missing or bad width/height");
  grid.resize(width, height, 1);
  for (int y = 0; y < height; ++y) {
    if (!std::getline(in, line)) return fail(error, path, n, "map has fewer rows than its height");
    ++n;
    strip_cr(line);
    if (int(line.size()) < width) return fail(error, path, n, "row shorter than the width");
    for (int x = 0; x < width; ++x) {
      const char c = line[std::size_t(x)];
      const bool passable = c == '.' || c == 'G' || c == 'S';
      grid.blocked[grid.index(Cell{x, y, 0})] = passable ? 0 : 1;
    }
  }
  return true;
}

bool read_scen(const std::string& path, std::vector<Problem>& problems, std::string& error) {
  std::ifstream in;
  if (!open(path, in, error)) return false;
  problems.clear();
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    strip_cr(line);
    if (line.empty()) continue;
    if (n == 1 && line.rfind("version", 0) == 0) continue;
    std::istringstream ls(line);
    Problem p;
    int w = 0, h = 0;
    if (!(ls >> p.bucket >> p.map >> w >> h >> p.start.x >> p.start.y >> p.goal.x >> p.goal.y >> p.optimal))
      return fail(error, path, n, "expected 9 columns");
    p.line = n;
    problems.push_back(p);
  }
  if (problems.empty()) return fail(error, path, n, "no problems");
  return true;
}

bool read_3dmap(const std::string& path, Grid& grid, std::string& error) {
  std::ifstream in;
  if (!open(path, in, error)) return false;
  std::string word;
  int x = 0, y = 0, z = 0;
  if (!(in >> word >> x >> y >> z) || word != "voxel" || x <= 0 || y <= 0 || z <= 0)
    return fail(error, path, 1, "expected 'voxel X Y Z'");
  grid.resize(x, y, z);
  int n = 1, vx, vy, vz;
  while (in >> vx >> vy >> vz) {
    ++n;
    const Cell c{vx, vy, vz};
    if (!grid.inside(c)) return fail(error, path, n, "voxel outside the box");
    grid.blocked[grid.index(c)] = 1;
  }
  if (!in.eof()) return fail(error, path, n + 1, "expected 'x y z'");
  return true;
}

bool read_3dscen(const std::string& path, std::vector<Problem>& problems, std::string& error) {
  std::ifstream in;
  if (!open(path, in, error)) return false;
  problems.clear();
  std::string line, map;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    strip_cr(line);
    if (line.empty()) continue;
    if (n == 1) {
      if (line.rfind("version", 0) != 0) return fail(error, path, n, "expected 'version 1'");
      continue;
    }
    if (n == 2 && line.find(' ') == std::string::npos) {
      map = line;
      continue;
    }
    std::istringstream ls(line);
    Problem p;
    double ratio = 0;
    if (!(ls >> p.start.x >> p.start.y >> p.start.z >> p.goal.x >> p.goal.y >> p.goal.z >> p.optimal >>
          ratio))
      return fail(error, path, n, "expected 8 columns");
    p.bucket = -1;
    p.map = map;
    p.line = n;
    problems.push_back(p);
  }
  if (problems.empty()) return fail(error, path, n, "no problems");
  return true;
}

bool read_any_map(const std::string& path, Grid& grid, std::string& error) {
  return ends_with(path, ".3dmap") ? read_3dmap(path, grid, error) : read_map(path, grid, error);
}

bool read_any_scen(const std::string& path, std::vector<Problem>& problems, std::string& error) {
  return ends_with(path, ".3dscen") ? read_3dscen(path, problems, error) : read_scen(path, problems, error);
}

}  // namespace cella::baselines
