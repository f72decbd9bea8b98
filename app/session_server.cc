#include "app/session_server.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <httplib.h>
#include <openssl/crypto.h>
#include <openssl/rand.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include "core/error.h"
#include "report/session.h"

namespace divelab::app {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// The address of the live data, beside the page. A dot segment: no file of
// the folder can be served under it (ResolveInside refuses dot names).
constexpr std::string_view kLivePath = "/.divelab/live.json";
// Set on the thread that answers connections beyond the queue's bound: each
// gets the 503 at once, without touching the folder.
thread_local bool t_overflow = false;

// httplib's own pool queues connections without bound (this version has no
// limit); this one keeps `max_waiting` and hands the rest to one thread that
// only says "busy". Written here because the library offers no bounded queue,
// only this interface to replace its own.
class BoundedPool final : public httplib::TaskQueue {
 public:
  BoundedPool(int threads, int max_waiting) : max_waiting_(static_cast<size_t>(max_waiting)) {
    for (int i = 0; i < threads; ++i) workers_.emplace_back([this] { Work(queue_, false); });
    workers_.emplace_back([this] { Work(overflow_, true); });
  }
  ~BoundedPool() override { shutdown(); }

  void enqueue(std::function<void()> fn) override {
    {
      std::lock_guard lock(mutex_);
      (queue_.size() < max_waiting_ ? queue_ : overflow_).push_back(std::move(fn));
    }
    ready_.notify_all();
  }

  void shutdown() override {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      stopping_ = true;
    }
    ready_.notify_all();
    for (auto& t : workers_) t.join();
  }

 private:
  void Work(std::deque<std::function<void()>>& queue, bool overflow) {
    t_overflow = overflow;
    for (;;) {
      std::function<void()> fn;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [&] { return stopping_ || !queue.empty(); });
        if (queue.empty()) return;  // stopping, and nothing left to answer
        fn = std::move(queue.front());
        queue.pop_front();
      }
      fn();  // answers the connection and closes it
    }
  }

  const size_t max_waiting_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> queue_, overflow_;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

std::string RandomToken() {
  unsigned char bytes[16];
  if (RAND_bytes(bytes, sizeof bytes) != 1)
    throw ResourceError("could not draw a random access token (OpenSSL's RAND_bytes failed)");
  std::string hex;
  for (const unsigned char b : bytes) hex += fmt::format("{:02x}", b);
  return hex;
}

std::string ContentType(const fs::path& file) {
  static const std::pair<const char*, const char*> kTypes[] = {
      {".html", "text/html; charset=utf-8"},
      {".json", "application/json"},
      {".csv", "text/csv; charset=utf-8"},
      {".txt", "text/plain; charset=utf-8"},
      {".yaml", "text/plain; charset=utf-8"},
      {".md", "text/plain; charset=utf-8"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".svg", "image/svg+xml"},
      {".mp4", "video/mp4"},
      {".webm", "video/webm"},
      {".trc", "text/plain; charset=utf-8"},
  };
  const std::string ext = file.extension().string();
  for (const auto& [e, type] : kTypes)
    if (ext == e) return type;
  return "application/octet-stream";
}

// Every response: never framed by another site, no referrer (the token is in
// the address), the declared type only.
void SecurityHeaders(httplib::Response& res, bool html) {
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "no-referrer");
  res.set_header("X-Frame-Options", "DENY");
  // An HTML page carries its own policy (hashes of its scripts) in a meta
  // element; a second policy here only narrows it. Anything else may run
  // nothing at all.
  res.set_header("Content-Security-Policy", html ? "frame-ancestors 'none'"
                                                 : "default-src 'none'; frame-ancestors 'none'; "
                                                   "sandbox");
}

void Plain(httplib::Response& res, int status, const std::string& text) {
  res.status = status;
  SecurityHeaders(res, false);
  res.set_header("Cache-Control", "no-store");
  res.set_content(text + "\n", "text/plain; charset=utf-8");
}

}  // namespace

void SessionServerOptions::Check() const {
  if (bind_address.empty()) throw ConfigError("--bind is empty", {.key = "--bind"});
  if (port < 0 || port > 65535)
    throw ConfigError(fmt::format("--port {} is not a TCP port (0..65535; 0: any free one)", port),
                      {.key = "--port"});
  if (threads < 1 || threads > 256)
    throw ConfigError(fmt::format("--threads {} is out of range (1..256)", threads),
                      {.key = "--threads"});
  if (max_waiting_connections < 0 || max_waiting_connections > 100000)
    throw ConfigError(
        fmt::format("--queue {} is out of range (0..100000)", max_waiting_connections),
        {.key = "--queue"});
  for (const char c : token)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_')
      throw ConfigError("the access token may hold only letters, digits, '-' and '_'",
                        {.key = "--token"});
}

bool IsLoopbackAddress(std::string_view address) {
  if (address == "localhost" || address == "::1") return true;
  in_addr v4{};
  const std::string a(address);
  return inet_pton(AF_INET, a.c_str(), &v4) == 1 && (ntohl(v4.s_addr) >> 24) == 127;
}

std::optional<fs::path> ResolveInside(const fs::path& root, std::string_view url_path) {
  if (url_path.empty() || url_path.front() != '/') return std::nullopt;
  fs::path candidate = root;
  size_t start = 1;
  while (start <= url_path.size()) {
    const size_t end = std::min(url_path.find('/', start), url_path.size());
    const std::string_view segment = url_path.substr(start, end - start);
    if (segment.empty() || segment.front() == '.' ||
        segment.find_first_of(std::string_view("\0\\", 2)) != std::string_view::npos)
      return std::nullopt;
    candidate /= std::string(segment);
    start = end + 1;
  }
  std::error_code ec;
  const fs::path real = fs::canonical(candidate, ec);
  if (ec) return std::nullopt;
  // Inside: `root`'s components are the first of `real`'s.
  auto r = root.begin(), p = real.begin();
  for (; r != root.end(); ++r, ++p)
    if (p == real.end() || *r != *p) return std::nullopt;
  if (!fs::is_regular_file(real, ec)) return std::nullopt;
  return real;
}

struct SessionServer::Impl {
  fs::path root;
  SessionServerOptions options;
  report::LiveSessionPage page;
  httplib::Server http;
  int port = 0;
  std::future<void> serving;  // Start()'s thread
  // Set from the caller's thread, read on the server's: behind a mutex.
  std::mutex on_response_mutex;
  std::function<void(const std::string&, const std::string&, int)> on_response;

  std::mutex live_mutex;
  std::string live_fingerprint;
  std::optional<Json> live;

  // What the live data is made of, as names, times and sizes: session.json
  // and each dive folder's record, summary and report. A few stat calls per
  // dive, where the data itself parses every summary: the data is made again
  // only when this changes, however many tablets poll.
  std::string Fingerprint() const {
    std::string fp;
    const auto add = [&fp](const fs::path& file) {
      std::error_code time_ec, size_ec;
      const auto t = fs::last_write_time(file, time_ec);
      const auto size = fs::file_size(file, size_ec);
      fp += file.filename().string() +
            (time_ec || size_ec ? std::string("-")
                                : fmt::format("@{}#{}", t.time_since_epoch().count(), size)) +
            ";";
    };
    add(root / "session.json");
    std::error_code ec;
    std::vector<fs::path> dives;
    for (const auto& e : fs::directory_iterator(root, ec))
      if (e.is_directory(ec)) dives.push_back(e.path());
    std::sort(dives.begin(), dives.end());
    for (const auto& d : dives) {
      fp += d.filename().string() + "/";
      for (const char* f : {"batch.json", "summary.json", "report.html"}) add(d / f);
    }
    return fp;
  }

  // The live data, made again when the folder changed; a folder that cannot
  // be read is a divelab::Error for the caller to answer with.
  Json Live() {
    std::string fp = Fingerprint();
    std::lock_guard lock(live_mutex);
    if (!live || fp != live_fingerprint) {
      live = report::LoadLiveSessionData(root);
      live_fingerprint = std::move(fp);
    }
    return *live;
  }

  // The request's path below the token, or nullopt when the token is needed
  // and missing or wrong.
  std::optional<std::string> BelowToken(const std::string& path) const {
    if (options.token.empty()) return path;
    const std::string prefix = "/" + options.token;
    if (path.size() < prefix.size() ||
        CRYPTO_memcmp(path.data(), prefix.data(), prefix.size()) != 0)
      return std::nullopt;
    if (path.size() == prefix.size()) return "";  // redirected to ".../"
    if (path[prefix.size()] != '/') return std::nullopt;
    return path.substr(prefix.size());
  }

  void Answer(const httplib::Request& req, httplib::Response& res) {
    const auto below = BelowToken(req.path);
    if (!below) {
      Plain(res, 403,
            "divelab serve: this address needs the access token: open the address `divelab "
            "serve` printed, with its token");
      return;
    }
    if (below->empty()) {  // the token alone: relative links need the slash
      SecurityHeaders(res, false);
      res.set_redirect("/" + options.token + "/", 301);
      return;
    }
    if (*below == "/" || *below == kLivePath) {
      Json data;
      try {
        data = Live();
      } catch (const Error& e) {
        Plain(res, 503,
              fmt::format("divelab serve: the session folder cannot be read now: {}", e.what()));
        return;
      }
      SecurityHeaders(res, *below == "/");
      res.set_header("Cache-Control", "no-store");
      if (*below == "/")
        res.set_content(page.Render(data), "text/html; charset=utf-8");
      else
        res.set_content(data.dump(), "application/json");
      return;
    }
    const auto file = ResolveInside(root, *below);
    if (!file) {
      Plain(res, 404, "divelab serve: no such file in the session folder");
      return;
    }
    auto in = std::make_shared<std::ifstream>(*file, std::ios::binary);
    std::error_code ec;
    const auto size = fs::file_size(*file, ec);
    if (!*in || ec) {
      Plain(res, 404, "divelab serve: no such file in the session folder");
      return;
    }
    SecurityHeaders(res, file->extension() == ".html");
    res.set_header("Cache-Control", "no-cache");
    // Streamed in pieces: an overlay video is tens of megabytes, and every
    // tablet may ask for it at once.
    res.set_content_provider(static_cast<size_t>(size), ContentType(*file),
                             [in](size_t offset, size_t length, httplib::DataSink& sink) {
                               char buffer[64 * 1024];
                               in->clear();
                               in->seekg(static_cast<std::streamoff>(offset));
                               const auto want =
                                   static_cast<std::streamsize>(std::min(length, sizeof buffer));
                               in->read(buffer, want);
                               const auto got = in->gcount();
                               // A file cut short since it was opened ends the response.
                               return got > 0 && sink.write(buffer, static_cast<size_t>(got));
                             });
  }
};

SessionServer::SessionServer(const fs::path& session_dir, SessionServerOptions options)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  Impl& s = *impl_;
  std::error_code ec;
  s.root = fs::canonical(session_dir, ec);
  if (ec || !fs::is_directory(s.root))
    throw Error("the session folder does not exist", {.file = session_dir.string()},
                "give the --out folder of `divelab batch`");
  if (!fs::is_regular_file(s.root / "session.json"))
    throw Error("not a session folder (no session.json)", {.file = session_dir.string()},
                "give the --out folder of `divelab batch`");
  if (options.token.empty() && !IsLoopbackAddress(options.bind_address))
    options.token = RandomToken();
  s.options = std::move(options);

  auto& http = s.http;
  const int threads = s.options.threads, waiting = s.options.max_waiting_connections;
  http.new_task_queue = [threads, waiting] { return new BoundedPool(threads, waiting); };
  // One request per connection: a kept-alive connection would hold one of
  // the few threads idle for seconds while others wait.
  http.set_keep_alive_max_count(1);
  http.set_read_timeout(5, 0);
  http.set_write_timeout(5, 0);
  http.set_payload_max_length(1024);  // GET and HEAD carry no body
  // Address reuse for a quick restart, but not the library's default port
  // sharing (SO_REUSEPORT): a second server on the same port must fail, not
  // take half of the first one's connections.
  http.set_socket_options([](int sock) {
    const int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  http.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    if (t_overflow) {
      res.set_header("Retry-After", "1");
      Plain(res, 503, "divelab serve: too many connections at once; try again in a second");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.method != "GET" && req.method != "HEAD") {
      res.set_header("Allow", "GET, HEAD");
      Plain(res, 405, "divelab serve is read-only: GET and HEAD only");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  http.Get(".*", [this](const httplib::Request& req, httplib::Response& res) {
    impl_->Answer(req, res);
  });
  http.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        Plain(res, 500, "divelab serve: internal error answering this request");
      });
  http.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
    std::function<void(const std::string&, const std::string&, int)> callback;
    {
      std::lock_guard lock(impl_->on_response_mutex);
      callback = impl_->on_response;
    }
    if (!callback) return;
    const auto below = impl_->BelowToken(req.path);
    callback(req.method, below ? *below : std::string("(no token)"), res.status);
  });
}

SessionServer::~SessionServer() {
  try {
    Stop();
  } catch (const Error&) {
    // The serving thread's own failure: nothing to do about it here.
  }
}

int SessionServer::Start() {
  Impl& s = *impl_;
  const std::string& host = s.options.bind_address;
  if (s.options.port == 0) {
    s.port = s.http.bind_to_any_port(host);
  } else {
    s.port = s.http.bind_to_port(host, s.options.port) ? s.options.port : -1;
  }
  if (s.port <= 0)
    throw ResourceError(fmt::format("cannot listen on {} port {}", host, s.options.port),
                        {.key = "--port"},
                        "the port may be in use (another divelab serve?) or the address not this "
                        "machine's: choose another --port or --bind");
  s.serving = std::async(std::launch::async, [&http = s.http] {
    if (!http.listen_after_bind() && http.is_running())
      throw ResourceError("the server stopped listening");
  });
  return s.port;
}

void SessionServer::Stop() {
  if (!impl_ || !impl_->serving.valid()) return;
  // httplib's stop() does nothing until the thread is listening: asked again
  // until the thread has ended.
  do impl_->http.stop();
  while (impl_->serving.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready);
  impl_->serving.get();
}

std::string SessionServer::Url() const {
  const Impl& s = *impl_;
  std::string host = s.options.bind_address;
  if (host == "0.0.0.0" || host == "::") {
    char name[256] = {};
    host = gethostname(name, sizeof name - 1) == 0 && name[0] != '\0' ? name : "THIS-MACHINE";
  }
  if (host.find(':') != std::string::npos) host = "[" + host + "]";
  return fmt::format("http://{}:{}/{}", host, s.port,
                     s.options.token.empty() ? "" : s.options.token + "/");
}

const std::string& SessionServer::token() const { return impl_->options.token; }

void SessionServer::OnResponse(
    std::function<void(const std::string&, const std::string&, int)> callback) {
  std::lock_guard lock(impl_->on_response_mutex);
  impl_->on_response = std::move(callback);
}

}  // namespace divelab::app
