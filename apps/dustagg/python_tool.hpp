// The Python that draws dustagg's figures (apps/python/dustagg, on numpy, h5py and matplotlib): which
// interpreter has those modules, and running one of the package's modules with it.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace dustagg::app {

struct PythonInterpreter {
  std::string command;     // as found: DUSTAGG_PYTHON's value, "python3", or "/usr/bin/python3"
  std::string executable;  // what it runs (sys.executable)
  std::string chosen_by;   // "DUSTAGG_PYTHON", "PATH" or "system"
};

struct PythonSearch {
  std::optional<PythonInterpreter> found;
  std::vector<std::string> rejected;  // "python3 (/root/.pyenv/.../python3): lacks h5py, matplotlib", ...
  std::vector<std::string> debian_packages;  // that would bring the missing modules
  std::string package_dir;            // where the dustagg package is taken from: the checkout, or "installed"
  // One line saying why none was found, naming the missing modules and how to get them.
  std::string problem() const;
};

// DUSTAGG_PYTHON if set (and only it), else python3 on PATH, else /usr/bin/python3 (a pyenv or virtual
// environment first on PATH often lacks Debian's modules): the first that imports numpy, h5py,
// matplotlib and the dustagg package. The package comes from the checkout dustagg was built from when
// it is still there (prepended to PYTHONPATH), else from an installation (pip install ./apps/python).
PythonSearch find_python();

// Runs `python -m module args...` with the standard streams passed through; returns its exit status.
int run_python_module(const PythonInterpreter& python, const std::string& module, const std::vector<std::string>& args);

}  // namespace dustagg::app
