#include "support/cli.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fcntl.h>
#include <fstream>
#include <iterator>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "crust/util/error.hpp"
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

int start_cli(const std::vector<std::string>& args, const std::filesystem::path& log,
              const std::vector<std::string>& env) {
  return start_program(CRUST_CLI_PATH, args, log, env);
}

int start_program(const std::filesystem::path& program, const std::vector<std::string>& args,
                  const std::filesystem::path& log, const std::vector<std::string>& env) {
  std::vector<std::string> argv_text{program.string()};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  for (const auto& e : env) ::putenv(const_cast<char*>(e.c_str()));
  const int in = ::open("/dev/null", O_RDONLY);
  const int out = ::open(log.empty() ? "/dev/null" : log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(in, 0);
  ::dup2(out, 1);
  ::dup2(out, 2);
  ::execv(argv[0], argv.data());
  ::_exit(127);
}

int wait_cli(int pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) < 0) return -1000;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

bool wait_for_path(const std::filesystem::path& path, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::error_code ec;
  while (!std::filesystem::exists(path, ec)) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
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
