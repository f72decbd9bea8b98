// Streaming a rendered recording to `divelab practice --live` on loopback,
// for the e2e tests and bench/practice_live_bench: a free UDP port, a
// command in the background, and whether something listens on the port.
#pragma once

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <spawn.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <string>

extern char** environ;

namespace divelab::testing_support {

/// A UDP port on 127.0.0.1 that was free a moment ago.
inline int FreeUdpPort() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  close(fd);
  return ntohs(a.sin_port);
}

/// Starts a shell command line in the background; the pid is the
/// command's own (exec), so that a signal reaches it. -1: not started.
inline pid_t StartInBackground(const std::string& command) {
  const std::string line = "exec " + command;
  const char* argv[] = {"/bin/sh", "-c", line.c_str(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0)
    return -1;
  return pid;
}

/// Whether a UDP socket is bound to `port` (FFmpeg listening).
inline bool UdpPortBound(int port) {
  std::ifstream in("/proc/net/udp");
  const std::string table{std::istreambuf_iterator<char>(in), {}};
  return table.find(fmt::format(":{:04X} ", port)) != std::string::npos;
}

}  // namespace divelab::testing_support
