#include "python_tool.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <sys/wait.h>
#include <unistd.h>

namespace dustagg::app {

namespace {

namespace fs = std::filesystem;

// What the figures need; the Debian package of each is python3-NAME.
constexpr std::array<const char*, 3> required_modules{"numpy", "h5py", "matplotlib"};

std::string shell_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Prints the interpreter's executable on the first line and the missing modules on the second.
constexpr const char* probe_script =
    "import importlib.util, sys\n"
    "names = sys.argv[1:]\n"
    "print(sys.executable)\n"
    "print(' '.join(n for n in names if importlib.util.find_spec(n) is None))\n";

struct Probe {
  bool runs = false;
  std::string executable, missing;
};

Probe probe(const std::string& command) {
  std::string line = shell_quoted(command) + " -c " + shell_quoted(probe_script);
  for (const char* module : required_modules) line += std::string(" ") + module;
  line += " dustagg 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(line.c_str(), "r"), pclose);
  if (!pipe) return {};
  std::string output;
  std::array<char, 512> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe.get())) output += buffer.data();
  const int status = pclose(pipe.release());
  std::istringstream lines(output);
  Probe p;
  std::getline(lines, p.executable);
  std::getline(lines, p.missing);
  p.runs = status == 0 && !p.executable.empty();
  return p;
}

// The package in the checkout this binary was built from, put first on PYTHONPATH while it exists.
std::string use_checkout_package() {
  const fs::path dir = DUSTAGG_PYTHON_SOURCE_DIR;
  if (!fs::is_directory(dir / "dustagg")) return "installed";
  const char* old = std::getenv("PYTHONPATH");
  const std::string path = old && *old ? dir.string() + ":" + old : dir.string();
  setenv("PYTHONPATH", path.c_str(), 1);
  return dir.string();
}

}  // namespace

std::string PythonSearch::problem() const {
  std::string missing;
  for (const std::string& r : rejected) missing += (missing.empty() ? "" : "; ") + r;
  const std::string install =
      debian_packages.empty() ? "" : fmt::format(" (Debian: apt-get install {})", fmt::join(debian_packages, " "));
  const char* choose = std::getenv("DUSTAGG_PYTHON") ? "" : "; or set DUSTAGG_PYTHON to an interpreter that has them";
  return fmt::format("the figures need a Python 3 with numpy, h5py and matplotlib and the dustagg package (from {}): {}{}{}",
                     package_dir, missing, install, choose);
}

PythonSearch find_python() {
  PythonSearch search;
  search.package_dir = use_checkout_package();
  std::vector<std::pair<std::string, std::string>> candidates;  // command, chosen_by
  if (const char* chosen = std::getenv("DUSTAGG_PYTHON"); chosen && *chosen) candidates.emplace_back(chosen, "DUSTAGG_PYTHON");
  else candidates = {{"python3", "PATH"}, {"/usr/bin/python3", "system"}};
  for (const auto& [command, chosen_by] : candidates) {
    const Probe p = probe(command);
    if (!p.runs) {
      search.rejected.push_back(fmt::format("{} ({}) does not run", command, chosen_by));
    } else if (!p.missing.empty()) {
      std::istringstream names(p.missing);
      std::vector<std::string> modules;
      for (std::string name; names >> name;) {
        modules.push_back(name);
        const std::string debian = "python3-" + name;
        if (name != "dustagg" && std::find(search.debian_packages.begin(), search.debian_packages.end(), debian) == search.debian_packages.end())
          search.debian_packages.push_back(debian);
      }
      search.rejected.push_back(fmt::format("{} ({}) lacks {}", command, p.executable, fmt::join(modules, ", ")));
    } else {
      search.found = PythonInterpreter{command, p.executable, chosen_by};
      break;
    }
  }
  return search;
}

int run_python_module(const PythonInterpreter& python, const std::string& module, const std::vector<std::string>& args) {
  std::vector<std::string> words{python.executable, "-m", module};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t child = fork();
  if (child < 0) throw std::runtime_error("cannot start Python: fork failed");
  if (child == 0) {
    execv(argv[0], argv.data());
    std::fprintf(stderr, "dustagg: error: cannot run '%s'\n", argv[0]);
    _exit(127);
  }
  int status = 0;
  while (waitpid(child, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error("cannot wait for Python");
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace dustagg::app
