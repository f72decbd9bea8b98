// `divelab serve`: what it serves, what it refuses, and how it behaves under
// many clients. Requests go out as raw bytes on a socket, so that a test
// sends exactly what an attacker would (no client library normalising the
// path on its way).
#include "app/session_server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <future>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "tests/support/chromium.h"

namespace divelab::app {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

void Write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// A session folder as `divelab batch` leaves it: dives "a" and "c" analysed
// ("c" last), "b" not yet; a report page per analysed dive; a file outside.
struct SessionFolder {
  fs::path root, dir, outside;
  std::string report_a;  // a's report.html, large enough to be sent in pieces

  explicit SessionFolder(const std::string& name) {
    root = fs::temp_directory_path() / ("divelab_serve_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(root);
    dir = root / "session";
    outside = root / "outside";
    Write(outside / "secret.txt", "SECRET-OUTSIDE");
    Json session{
        {"format", "divelab session 1"}, {"source", "/videos"}, {"entries", Json::array()}};
    for (const std::string id : {"a", "b", "c"}) {
      session["entries"].push_back({{"video", "/videos/" + id + ".mp4"},
                                    {"id", id},
                                    {"athlete", id == "c" ? "Ben" : "Ann"},
                                    {"dive", "101B"},
                                    {"board", ""},
                                    {"fulcrum", ""},
                                    {"board_height_m", nullptr},
                                    {"date", "2026-12-24"},
                                    {"notes", ""},
                                    {"config", ""}});
    }
    Write(dir / "session.json", session.dump());
    Finish("a", 4.6);
    Finish("c", 4.9);
    report_a = "<!DOCTYPE html><title>a</title>";
    for (int i = 0; i < 40000; ++i) report_a += "<p>row " + std::to_string(i) + "</p>";
    Write(dir / "a" / "report.html", report_a);
  }
  ~SessionFolder() { fs::remove_all(root); }

  // session.json as a live practice leaves it: one take, recorded for
  // `seconds`, still recording or ended.
  void Recording(double seconds, const std::string& ended_because) const {
    std::ifstream in(dir / "session.json");
    Json session = Json::parse(in);
    in.close();
    session["practice"] = {{"live",
                            {{"source", "udp://0.0.0.0:5000"},
                             {"takes", Json::array({{{"take", 1},
                                                     {"folder", "recording/take-01"},
                                                     {"offset_s", 0.0},
                                                     {"duration_s", seconds},
                                                     {"ended_because", ended_because}}})}}}};
    Write(dir / "session.json", session.dump());
  }

  // Marks dive `id` analysed, with take-off velocity `vy` and its advice.
  void Finish(const std::string& id, double vy) const {
    Write(dir / id / "summary.json",
          Json{{"takeoff_y_m", 1.1},
               {"apex_height_m", 1.1 + vy * vy / (2 * 9.81)},
               {"takeoff_vy_m_per_s", vy},
               {"touchdown_vy_m_per_s", -3.6},
               {"contact_time_s", 0.45},
               {"advice",
                {{"final_conclusion_text", "Lead the take-off with the arms (" + id + ")"}}}}
              .dump());
    Write(dir / id / "batch.json", Json{{"format", "divelab batch record 1"},
                                        {"status", "done"},
                                        {"stage", ""},
                                        {"error_kind", ""},
                                        {"message", ""}}
                                       .dump());
  }
};

// A server on a free port, serving until the test ends.
struct Running {
  SessionServer server;
  int port = 0;
  Running(const fs::path& dir, SessionServerOptions options) : server(dir, options) {
    port = server.Start();
  }
};

SessionServerOptions AnyPort(const std::string& bind = "127.0.0.1") {
  SessionServerOptions o;
  o.port = 0;
  o.bind_address = bind;
  return o;
}

int Connect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  for (int attempt = 0; attempt < 100; ++attempt) {
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) return fd;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // still starting
  }
  ::close(fd);
  return -1;
}

struct Reply {
  int status = 0;
  std::string head, body;
  bool HeaderIs(const std::string& line) const { return head.find(line) != std::string::npos; }
};

Reply ReadReply(int fd) {
  std::string all;
  char buf[65536];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;)
    all.append(buf, static_cast<size_t>(n));
  ::close(fd);
  Reply r;
  const size_t end = all.find("\r\n\r\n");
  if (end == std::string::npos || all.size() < 12) return r;
  r.head = all.substr(0, end);
  r.body = all.substr(end + 4);
  r.status = std::stoi(all.substr(9, 3));
  return r;
}

// One request of exactly these bytes; the whole reply.
Reply Raw(int port, const std::string& request) {
  const int fd = Connect(port);
  if (fd < 0) return {};
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  return ReadReply(fd);
}

Reply Get(int port, const std::string& target, const std::string& method = "GET") {
  return Raw(port, method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
}

TEST(SessionServer, ServesTheLivePageTheReportsAndTheLatestDive) {
  const SessionFolder f("serves");
  Running r(f.dir, AnyPort());
  EXPECT_TRUE(r.server.token().empty());  // loopback: no token
  EXPECT_EQ(r.server.Url(), "http://127.0.0.1:" + std::to_string(r.port) + "/");

  const Reply page = Get(r.port, "/");
  ASSERT_EQ(page.status, 200) << page.head;
  EXPECT_TRUE(page.HeaderIs("Content-Type: text/html")) << page.head;
  EXPECT_TRUE(page.HeaderIs("Cache-Control: no-store")) << page.head;
  EXPECT_TRUE(page.HeaderIs("X-Content-Type-Options: nosniff")) << page.head;
  // The report's policy kept, with the one fetch the page makes allowed.
  EXPECT_NE(page.body.find("connect-src 'self'"), std::string::npos);
  EXPECT_NE(page.body.find("default-src 'none'"), std::string::npos);
  EXPECT_NE(page.body.find("id=\"latest\""), std::string::npos);
  EXPECT_NE(page.body.find("id=\"live-status\""), std::string::npos);

  const Reply report = Get(r.port, "/a/report.html");
  ASSERT_EQ(report.status, 200) << report.head;
  EXPECT_EQ(report.body, f.report_a);
  const Reply head = Get(r.port, "/a/report.html", "HEAD");
  EXPECT_EQ(head.status, 200);
  EXPECT_TRUE(head.body.empty());
  EXPECT_TRUE(head.HeaderIs("Content-Length: " + std::to_string(f.report_a.size()))) << head.head;

  // The file's own page, not live, is there too.
  EXPECT_EQ(Get(r.port, "/session.json").status, 200);

  const Reply live = Get(r.port, "/.divelab/live.json");
  ASSERT_EQ(live.status, 200) << live.head;
  const Json d = Json::parse(live.body);
  EXPECT_EQ(d["counts"]["done"], 2);
  EXPECT_EQ(d["counts"]["not_analysed"], 1);
  // "c" was finished last: it is the latest dive, with its numbers as the
  // report prints them and its advice.
  ASSERT_TRUE(d["latest"].is_object());
  EXPECT_EQ(d["latest"]["id"], "c");
  EXPECT_EQ(d["latest"]["advice"], "Lead the take-off with the arms (c)");
  bool vy = false;
  for (const auto& n : d["latest"]["numbers"])
    if (n["key"] == "takeoff_vy_m_per_s") vy = n["text"].get<std::string>().find("4.9") == 0;
  EXPECT_TRUE(vy) << d["latest"].dump();
  // A dive finished since: the generation moves, and it is the latest.
  const std::string generation = d["generation"];
  f.Finish("b", 4.7);
  const Json d2 = Json::parse(Get(r.port, "/.divelab/live.json").body);
  EXPECT_NE(d2["generation"], generation);
  EXPECT_EQ(d2["latest"]["id"], "b");
  EXPECT_EQ(d2["counts"]["done"], 3);
}

TEST(SessionServer, RefusesEveryPathThatLeavesTheFolder) {
  const SessionFolder f("traversal");
  fs::create_directory_symlink(f.outside, f.dir / "link");
  fs::create_symlink(f.outside / "secret.txt", f.dir / "a" / "secret.txt");
  Write(f.dir / "a" / ".report.html.tmp", "half-written");
  Running r(f.dir, AnyPort());
  for (const std::string& target : std::vector<std::string>{
           "/../outside/secret.txt", "/a/../../outside/secret.txt", "/%2e%2e/outside/secret.txt",
           "/a/%2E%2E/%2e%2e/outside/secret.txt", "/..%2foutside%2fsecret.txt",
           "/a/..%2F..%2Foutside%2Fsecret.txt", "/%252e%252e/outside/secret.txt",
           "/link/secret.txt", "/a/secret.txt", "/a/..%5c..%5coutside%5csecret.txt",
           "/a/report.html%00.txt", "//etc/passwd", "/a/.report.html.tmp", "/a/", "/a", "/%2e",
           "/a/./report.html", "/" + f.outside.string() + "/secret.txt"}) {
    const Reply reply = Get(r.port, target);
    EXPECT_TRUE(reply.status == 404 || reply.status == 400) << target << ": " << reply.head;
    EXPECT_EQ(reply.body.find("SECRET"), std::string::npos) << target;
    EXPECT_EQ(reply.body.find("half-written"), std::string::npos) << target;
    EXPECT_EQ(reply.body.find("report.html"), std::string::npos) << target;  // no listing
  }
  // The same folder's own files still come (a link inside to inside too).
  fs::create_symlink(f.dir / "a" / "report.html", f.dir / "a" / "same.html");
  EXPECT_EQ(Get(r.port, "/a/same.html").body, f.report_a);
}

TEST(SessionServer, AnswersOnlyGetAndHead) {
  const SessionFolder f("methods");
  Running r(f.dir, AnyPort());
  for (const std::string method : {"POST", "PUT", "DELETE", "PATCH", "OPTIONS"}) {
    const Reply reply = Raw(r.port, method +
                                        " /a/report.html HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                        "Content-Length: 2\r\n\r\nhi");
    EXPECT_EQ(reply.status, 405) << method << ": " << reply.head;
    EXPECT_TRUE(reply.HeaderIs("Allow: GET, HEAD")) << reply.head;
  }
  EXPECT_EQ(fs::file_size(f.dir / "a" / "report.html"), f.report_a.size());  // untouched
}

TEST(SessionServer, OffLoopbackEveryAddressNeedsTheToken) {
  const SessionFolder f("token");
  Running r(f.dir, AnyPort("0.0.0.0"));
  const std::string token = r.server.token();
  ASSERT_EQ(token.size(), 32u);
  EXPECT_NE(r.server.Url().find("/" + token + "/"), std::string::npos);
  const Reply no_token = Get(r.port, "/");
  EXPECT_EQ(no_token.status, 403);
  EXPECT_NE(no_token.body.find("access token"), std::string::npos);
  EXPECT_EQ(Get(r.port, "/a/report.html").status, 403);
  std::string wrong = token;
  wrong[0] = wrong[0] == 'a' ? 'b' : 'a';
  EXPECT_EQ(Get(r.port, "/" + wrong + "/").status, 403);
  EXPECT_EQ(Get(r.port, "/" + token + "x/").status, 403);
  EXPECT_EQ(Get(r.port, "/" + token.substr(0, 31) + "/").status, 403);
  // The token alone is sent on to its folder, so that relative links work.
  const Reply bare = Get(r.port, "/" + token);
  EXPECT_EQ(bare.status, 301);
  EXPECT_TRUE(bare.HeaderIs("Location: /" + token + "/")) << bare.head;
  EXPECT_EQ(Get(r.port, "/" + token + "/").status, 200);
  EXPECT_EQ(Get(r.port, "/" + token + "/.divelab/live.json").status, 200);
  EXPECT_EQ(Get(r.port, "/" + token + "/a/report.html").body, f.report_a);
  EXPECT_EQ(Get(r.port, "/" + token + "/../outside/secret.txt").status, 404);
  // A second server draws another token.
  Running other(f.dir, AnyPort("0.0.0.0"));
  EXPECT_NE(other.server.token(), token);
}

// Fifty clients at once: every answer is the whole file, or the documented
// 503 with Retry-After; nothing else, nothing cut short.
TEST(SessionServer, FiftyClientsAtOnceGetTheFileOrABusyAnswer) {
  const SessionFolder f("load");
  Running r(f.dir, AnyPort());
  std::vector<std::future<Reply>> replies;
  for (int i = 0; i < 50; ++i)
    replies.push_back(std::async(std::launch::async, [&r, i] {
      return Get(r.port, i % 5 == 0 ? "/.divelab/live.json" : "/a/report.html");
    }));
  int whole = 0, busy = 0;
  for (int i = 0; i < 50; ++i) {
    const Reply reply = replies[static_cast<size_t>(i)].get();
    if (reply.status == 503) {
      EXPECT_TRUE(reply.HeaderIs("Retry-After: 1")) << reply.head;
      ++busy;
    } else if (i % 5 == 0) {
      EXPECT_EQ(reply.status, 200) << reply.head;
      EXPECT_EQ(Json::parse(reply.body)["counts"]["done"], 2);
      ++whole;
    } else {
      EXPECT_EQ(reply.status, 200) << reply.head;
      EXPECT_EQ(reply.body, f.report_a);
      ++whole;
    }
  }
  EXPECT_EQ(whole + busy, 50);
  EXPECT_GE(whole, 8 + 1);  // the threads and at least one waiting
}

// Beyond the bound the answer is 503 at once; below it, a connection waits
// its turn and gets its file.
TEST(SessionServer, AConnectionBeyondTheQueueGetsABusyAnswerAtOnce) {
  const SessionFolder f("bound");
  SessionServerOptions o = AnyPort();
  o.threads = 1;
  o.max_waiting_connections = 1;
  Running r(f.dir, o);
  // A slow client holds the one thread (its request never ends)...
  const int slow = Connect(r.port);
  ::send(slow, "GET / HTTP/1.1\r\n", 16, MSG_NOSIGNAL);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // ...one more waits for it...
  const int waiting = Connect(r.port);
  const std::string get = "GET /a/report.html HTTP/1.1\r\nHost: x\r\n\r\n";
  ::send(waiting, get.data(), get.size(), MSG_NOSIGNAL);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // ...and the next is told to come back.
  const auto t0 = std::chrono::steady_clock::now();
  const Reply busy = Get(r.port, "/a/report.html");
  const double waited_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(busy.status, 503) << busy.head;
  EXPECT_TRUE(busy.HeaderIs("Retry-After: 1")) << busy.head;
  EXPECT_LT(waited_s, 2.0);  // not behind the slow client's 5 s read timeout
  ::send(slow, "Host: x\r\n\r\n", 11, MSG_NOSIGNAL);
  EXPECT_EQ(ReadReply(slow).status, 200);
  const Reply served = ReadReply(waiting);
  EXPECT_EQ(served.status, 200);
  EXPECT_EQ(served.body, f.report_a);
}

// The page in a browser: a dive that completes while it is open appears in
// the table and as the latest dive, without a reload; the page's self-check
// still passes (its polls are the only requests it makes).
TEST(SessionServer, ADiveThatCompletesAppearsOnTheOpenPage) {
  const SessionFolder f("browser");
  Running r(f.dir, AnyPort());
  std::atomic<int> polls = 0;
  r.server.OnResponse([&](const std::string&, const std::string& path, int) {
    // After the page's first poll: dive "b" completes.
    if (path == "/.divelab/live.json" && ++polls == 1) f.Finish("b", 4.7);
  });
  const auto dom = testing_support::RenderedDomOfUrl(r.server.Url(), 9000);
  if (!dom) GTEST_SKIP() << "Chromium is not installed (scripts/setup installs Debian's chromium)";
  EXPECT_GE(polls.load(), 2);
  const std::string status = dom->substr(dom->find("id=\"live-status\""), 400);
  EXPECT_NE(status.find("data-state=\"live\""), std::string::npos) << status;
  EXPECT_NE(status.find("data-updates=\"1\""), std::string::npos) << status;
  EXPECT_NE(dom->find("Latest dive #2: Ann · 101B"), std::string::npos);
  EXPECT_NE(dom->find("Lead the take-off with the arms (b)"), std::string::npos);
  EXPECT_NE(dom->find("3 analysed, 0 failed"), std::string::npos);
  // Its row, redrawn: analysed (it was "not analysed" when the page loaded).
  EXPECT_NE(dom->find("<td>b</td><td>Ann</td><td>101B</td><td>2026-12-24</td><td>done</td>"),
            std::string::npos);
  EXPECT_EQ(testing_support::SelfCheckAttribute(*dom, "data-status"), "pass")
      << testing_support::SelfCheckAttribute(*dom, "data-result");
}

TEST(SessionServer, ALivePracticeShowsItsRecordingWithoutRedrawingTheDives) {
  const SessionFolder f("recording");
  f.Recording(12.3, "still recording");
  Running r(f.dir, AnyPort());
  const Json d = Json::parse(Get(r.port, "/.divelab/live.json").body);
  ASSERT_TRUE(d["recording"].is_object()) << d.dump();
  EXPECT_EQ(d["recording"]["take"], 1);
  EXPECT_EQ(d["recording"]["recorded_s"], 12.3);
  EXPECT_EQ(d["recording"]["dives"], 3);
  EXPECT_EQ(d["recording"]["ended_because"], "still recording");
  // A segment later: the recording moves, the dives' generation does not
  // (the page redraws nothing else).
  f.Recording(74.6, "still recording");
  const Json d2 = Json::parse(Get(r.port, "/.divelab/live.json").body);
  EXPECT_EQ(d2["recording"]["recorded_s"], 74.6);
  EXPECT_EQ(d2["generation"], d["generation"]);

  const auto dom = testing_support::RenderedDomOfUrl(r.server.Url(), 4000);
  if (!dom) GTEST_SKIP() << "Chromium is not installed (scripts/setup installs Debian's chromium)";
  EXPECT_NE(dom->find("Recording take 1: 1:15 so far, 3 dives found."), std::string::npos)
      << dom->substr(0, 2000);
  f.Recording(80.0, "no data from the source for 10 s (a camera unplugged, a stream that stopped)");
  const auto ended = testing_support::RenderedDomOfUrl(r.server.Url(), 4000);
  ASSERT_TRUE(ended);
  EXPECT_NE(ended->find("Take 1 ended after 1:20 (no data from the source for 10 s"),
            std::string::npos);
}

TEST(SessionServer, BadOptionsAndFoldersAreNamedErrors) {
  const SessionFolder f("errors");
  SessionServerOptions o = AnyPort();
  o.port = 70000;
  try {
    SessionServer s(f.dir, o);
    ADD_FAILURE() << "port 70000 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "--port");
  }
  try {
    SessionServer s(f.outside, AnyPort());
    ADD_FAILURE() << "a folder without session.json accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no session.json"), std::string::npos) << e.what();
  }
  // A port in use is a resource error naming --port.
  Running first(f.dir, AnyPort());
  SessionServerOptions same = AnyPort();
  same.port = first.port;
  SessionServer second(f.dir, same);
  try {
    second.Start();
    ADD_FAILURE() << "bound a port in use";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kResource);
    EXPECT_EQ(e.context().key, "--port");
  }
}

}  // namespace
}  // namespace divelab::app
