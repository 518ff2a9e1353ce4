#include "support/cli_checks.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace crust::test {

namespace fs = std::filesystem;

Sandbox::Sandbox() {
  fs::create_directory(in);
  fs::create_directory(out);
}

bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

namespace {

Strings lines_with(const std::string& log, const std::string& level) {
  Strings lines;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);)
    if (has(line, level)) lines.push_back(line);
  return lines;
}

}  // namespace

Strings error_lines(const std::string& log) { return lines_with(log, " error "); }
Strings warning_lines(const std::string& log) { return lines_with(log, " warning "); }

void expect_failure(const CliResult& r, int status, const Strings& needles, const fs::path& out_dir) {
  EXPECT_EQ(r.status, status) << r.err;
  std::string message = r.err;
  if (status == 1) {
    const Strings errors = error_lines(r.err);
    ASSERT_EQ(errors.size(), 1u) << "expected one error line:\n" << r.err;
    message = errors[0];
  }
  for (const auto& n : needles) EXPECT_TRUE(has(message, n)) << "message lacks '" << n << "':\n" << r.err;
  EXPECT_EQ(dir_entries(out_dir), Strings{}) << "a failed run left files in " << out_dir;
}

void expect_bad_input(const std::string& name, const std::optional<std::string>& content, Strings needles,
                      const Strings& extra) {
  SCOPED_TRACE(name);
  const Sandbox box;
  if (content) write_text(box.in / name, *content);
  Strings args{"reconstruct", box.input(name), box.output("mesh.ply")};
  args.insert(args.end(), extra.begin(), extra.end());
  needles.push_back(name);
  expect_failure(run_cli(args), 1, needles, box.out);
}

}  // namespace crust::test
