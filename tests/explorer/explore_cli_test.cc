// `platoon explore` as a program: the address printed for --port 0, a clean stop on SIGINT and
// SIGTERM (exit 0), and a port in use or out of range as bad input (exit 2).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <regex>
#include <string>

#include "explorer_test_server.h"

namespace platoon::explorer {
namespace {

struct ExploreRun {
  int status = -1;
  std::string output;
};

// Runs the CLI with `arguments`; once a line of its output matches "serving", sends `signal`
// (0: none, wait for the exit).
ExploreRun RunExplore(const std::string& arguments, int signal_number) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    const std::string command = std::string("exec ") + PLATOON_CLI_PATH + " " + arguments;
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  ExploreRun run;
  char buffer[256];
  bool signalled = false;
  for (ssize_t got; (got = ::read(fds[0], buffer, sizeof buffer)) > 0;) {
    run.output.append(buffer, static_cast<std::size_t>(got));
    if (signal_number != 0 && !signalled && run.output.find("serving") != std::string::npos) {
      // The address is out; the server may still be entering its loop: a signal then must
      // not be lost either.
      ::kill(pid, signal_number);
      signalled = true;
    }
  }
  ::close(fds[0]);
  ::waitpid(pid, &run.status, 0);
  return run;
}

TEST(ExploreCliTest, PrintsTheAddressAndStopsCleanlyOnSigintAndSigterm) {
  for (int signal_number : {SIGINT, SIGTERM}) {
    const ExploreRun run = RunExplore("explore --port 0", signal_number);
    EXPECT_TRUE(std::regex_search(
        run.output, std::regex(R"(serving http://127\.0\.0\.1:[1-9][0-9]*/ \(Ctrl-C stops\))")))
        << run.output;
    EXPECT_THAT(run.output, ::testing::HasSubstr("stopped"));
    ASSERT_TRUE(WIFEXITED(run.status)) << run.output;
    EXPECT_EQ(WEXITSTATUS(run.status), 0) << run.output;
  }
}

TEST(ExploreCliTest, APortInUseOrOutOfRangeIsBadInput) {
  testing::TestServer busy;
  const ExploreRun in_use = RunExplore("explore --port " + std::to_string(busy.port()), 0);
  ASSERT_TRUE(WIFEXITED(in_use.status));
  EXPECT_EQ(WEXITSTATUS(in_use.status), 2);
  EXPECT_THAT(in_use.output, ::testing::HasSubstr(" is invalid: cannot listen on 127.0.0.1:"));
  const ExploreRun range = RunExplore("explore --port 70000", 0);
  ASSERT_TRUE(WIFEXITED(range.status));
  EXPECT_EQ(WEXITSTATUS(range.status), 2);
}

}  // namespace
}  // namespace platoon::explorer
