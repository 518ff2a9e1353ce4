#include "support/cli.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sys/wait.h>

#include "crust/error.hpp"
#include "support/test_data.hpp"

#ifndef CRUST_CLI_PATH
#error "CRUST_CLI_PATH must be defined (tests/CMakeLists.txt does it)"
#endif

namespace crust::test {
namespace {

/// POSIX shell single quoting: ' becomes '\''.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (const char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

}  // namespace

CliResult run_cli(const std::vector<std::string>& args, const std::filesystem::path& cwd) {
  return run_program(CRUST_CLI_PATH, args, cwd);
}

CliResult run_program(const std::filesystem::path& program, const std::vector<std::string>& args,
                      const std::filesystem::path& cwd) {
  const TempDir capture("cli-capture");
  std::string command;
  if (!cwd.empty()) command.append("cd ").append(shell_quote(cwd.string())).append(" && ");
  command += shell_quote(program.string());
  for (const auto& a : args) command.append(1, ' ').append(shell_quote(a));
  command.append(" </dev/null >").append(shell_quote((capture / "stdout").string()));
  command.append(" 2>").append(shell_quote((capture / "stderr").string()));
  const int raw = std::system(command.c_str());
  CliResult result;
  result.status = (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
  result.out = read_text(capture / "stdout");
  result.err = read_text(capture / "stderr");
  return result;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw resource_error("write_text: cannot write " + path.string());
}

std::vector<std::string> dir_entries(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace crust::test
