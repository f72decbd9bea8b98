// `divelab serve DIR`: the session folder over HTTP, read-only, with the
// session page updating itself as dives complete (app/session_server.h).
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <csignal>
#include <iostream>

#include "app/cli_support.h"
#include "app/command.h"
#include "app/session_server.h"

namespace divelab::app {
namespace {

struct ServeArgs {
  std::string dir;
  SessionServerOptions options;
};

int RunServe(const ServeArgs& args) {
  // SIGINT and SIGTERM are taken by this thread with sigwait, not by a
  // handler: stopping the server is not something a handler may do. Blocked
  // before the server's threads start, so that they inherit the mask.
  const sigset_t stop_signals = StopSignals();
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  SessionServer server(args.dir, args.options);
  server.OnResponse([](const std::string& method, const std::string& path, int status) {
    spdlog::info("serve: {} {} {}", method, path, status);
  });
  server.Start();
  std::cout << "serving " << args.dir << " at " << server.Url() << "\n";
  if (!server.token().empty())
    std::cout << "the address holds an access token: share it only with the coaches who should "
                 "see the session\n";
  std::cout << "Ctrl-C stops" << std::endl;
  int signal = 0;
  sigwait(&stop_signals, &signal);
  server.Stop();
  std::cerr << "serve: stopped (" << (signal == SIGINT ? "SIGINT" : "SIGTERM") << ")\n";
  return 0;
}

}  // namespace

Command RegisterServe(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<ServeArgs>();
  auto* cmd = app.add_subcommand(
      "serve",
      "a session folder over HTTP, read-only: the session page (updating itself as dives "
      "complete, the latest dive large) and every dive's report; loopback unless --bind says "
      "otherwise, and then behind a random access token in the address it prints");
  cmd->add_option("DIR", args->dir, "the --out folder of `divelab batch`")->required();
  cmd->add_option("--port", args->options.port, "TCP port (0: any free one)")
      ->capture_default_str();
  cmd->add_option("--bind", args->options.bind_address,
                  "address to listen on; 0.0.0.0 serves the local network, behind an access "
                  "token")
      ->capture_default_str();
  cmd->add_option("--threads", args->options.threads, "requests answered at once")
      ->capture_default_str();
  cmd->add_option("--queue", args->options.max_waiting_connections,
                  "connections that may wait for a thread; more get 503 Retry-After")
      ->capture_default_str();
  return {cmd, [args] { return RunServe(*args); }};
}

}  // namespace divelab::app
