// `divelab serve`: a small read-only HTTP server for a session folder (a
// batch's --out): the session page, live, and every file the analyses wrote,
// so that a coach at the pool's edge reads each dive's report on a tablet as
// soon as it is done. Safe by default: loopback unless told otherwise, and
// then only behind a random access token in the address; GET and HEAD only;
// only regular files that resolve inside the folder; no listings; a bounded
// queue with a documented 503 beyond it.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace divelab::app {

/// How `divelab serve` listens.
struct SessionServerOptions {
  /// The address to listen on (--bind). A loopback address (127.0.0.1, ::1,
  /// localhost) is served as is; any other needs the access token.
  std::string bind_address = "127.0.0.1";
  /// The port (--port); 0 takes any free one (the tests do).
  int port = 8080;
  /// Requests answered at once (--threads); the rest wait in the queue.
  int threads = 8;
  /// Connections that may wait for a thread; one more gets a 503 with
  /// Retry-After (--queue).
  int max_waiting_connections = 32;
  /// The access token; "" makes a random one when the address is not loopback.
  std::string token;
  /// Throws divelab::ConfigError naming the option.
  void Check() const;
};

/// True for 127.0.0.0/8, ::1 and "localhost".
bool IsLoopbackAddress(std::string_view address);

/// The regular file under `root` (already canonical) that a request's
/// decoded path names, or nullopt: any segment that is empty, "." or "..",
/// starts with a dot (temporary and hidden files), or holds a NUL or a
/// backslash; anything that resolves outside `root` (through a symbolic link
/// too); anything that is not a regular file.
std::optional<std::filesystem::path> ResolveInside(const std::filesystem::path& root,
                                                   std::string_view url_path);

/// The server: Start() serves on a thread of its own until Stop().
class SessionServer {
 public:
  /// Throws divelab::Error when `session_dir` is not a session folder (no
  /// session.json) or the report's assets are missing.
  SessionServer(const std::filesystem::path& session_dir, SessionServerOptions options);
  ~SessionServer();
  SessionServer(const SessionServer&) = delete;
  SessionServer& operator=(const SessionServer&) = delete;

  /// Binds the address and serves on a thread of its own (which inherits
  /// the caller's signal mask); returns the port. divelab::ResourceError
  /// when it cannot bind (in use, not this machine's address).
  int Start();
  /// Stops serving and waits for the serving thread; a stop that comes
  /// before the thread is listening is not lost. Idempotent.
  void Stop();
  /// The address to open: "http://HOST:PORT/" or ".../TOKEN/".
  std::string Url() const;
  /// The access token ("" on loopback without one).
  const std::string& token() const;
  /// Called after each response (method, path without the token, status),
  /// on the server's threads: the -v access log. May be set while serving.
  void OnResponse(std::function<void(const std::string&, const std::string&, int)> callback);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace divelab::app
