// `meshprep serve` and `meshprep submit` end to end: the real binary on a free loopback port in a
// temp state dir. Auth and size refused before the body is read, 50 jobs from 8 clients, kill -9
// mid-job then restart, cancellation, path escapes, idempotency, metrics, submit's exit codes.
// Every wait is bounded; no timing threshold is asserted.
#include "io/mesh_io.h"
#include "tests/support/process.h"
#include "tests/support/shapes.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;
using meshprep::test::read_text;
using meshprep::test::run_command;
using meshprep::test::TempDir;
using meshprep::test::write_text;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

const std::string kBin = MESHPREP_BINARY;
const std::string kToken = "test-token-0123456789abcdef";

std::string job_json(const std::string& input, const std::string& stages = R"([{"type": "clean"}])",
                     const std::string& gates = "{}", const std::string& mesh_out = "out/result.stl") {
  return R"({"version": 1, "name": "t", "input": {"path": ")" + input + R"("}, "stages": )" + stages +
         R"(, "output": {"mesh": ")" + mesh_out + R"(", "report": "out/report.json", "html": "out/report.html"}, "gates": )" +
         gates + "}";
}

// Enough work (a 327k-face sphere, cleaned three times, then the quality report) that a test can
// see the job running before it ends.
std::string long_job_json() {
  return job_json("big.stl", R"([{"type": "clean"}, {"type": "clean"}, {"type": "clean"}])");
}

// The server as a child process: started, killed (-9) and restarted on the same state dir.
class Server {
 public:
  Server(fs::path state, fs::path data, fs::path token_file, std::vector<std::string> extra)
      : state_(std::move(state)), data_(std::move(data)), token_file_(std::move(token_file)), extra_(std::move(extra)) {}
  ~Server() { stop(); }

  void start() {
    const fs::path out = state_.parent_path() / ("server_" + std::to_string(starts_++) + ".out");
    std::vector<std::string> args = {kBin, "serve", "--port", "0", "--data-root", data_.string(), "--state-dir",
                                     state_.string(), "--token-file", token_file_.string(), "--log-level", "warn"};
    if (::geteuid() == 0) args.push_back("--allow-root");  // CI containers often run tests as root
    args.insert(args.end(), extra_.begin(), extra_.end());
    pid_ = ::fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(kBin.c_str(), argv.data());
      ::_exit(127);
    }
    static const std::regex listening(R"re("listening":"http://127\.0\.0\.1:(\d+)")re");
    for (int i = 0; i < 300 && port_ == 0; ++i) {
      std::smatch m;
      const std::string text = read_text(out);
      if (std::regex_search(text, m, listening)) port_ = std::stoi(m[1]);
      else std::this_thread::sleep_for(50ms);
    }
    ASSERT_GT(port_, 0) << read_text(out);
  }
  void kill9() {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1, port_ = 0;
  }
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 600; ++i) {
      if (::waitpid(pid_, nullptr, WNOHANG) == pid_) return void(pid_ = -1);
      std::this_thread::sleep_for(50ms);
    }
    kill9();
  }
  int port() const { return port_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  httplib::Client client(bool auth = true) const {
    httplib::Client c("127.0.0.1", port_);
    if (auth) c.set_bearer_token_auth(kToken);
    c.set_read_timeout(60);
    return c;
  }

 private:
  fs::path state_, data_, token_file_;
  std::vector<std::string> extra_;
  pid_t pid_ = -1;
  int port_ = 0;
  int starts_ = 0;
};

class Serve : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(data_);
    write_text(token_file_, kToken + "\n");
    fs::permissions(token_file_, fs::perms::owner_read | fs::perms::owner_write);
    meshprep::io::write_mesh(meshprep::test::box({0, 0, 0}, {2, 1, 1}, 3), data_ / "box.stl");
  }
  void start(std::vector<std::string> extra = {}) {
    server_ = std::make_unique<Server>(dir_ / "state", data_, token_file_, std::move(extra));
    server_->start();
  }
  void write_big_mesh() { meshprep::io::write_mesh(meshprep::test::sphere({0, 0, 0}, 1, 7), data_ / "big.stl"); }

  std::string post_json(const std::string& body, int expect = 202, const std::string& key = "") {
    auto c = server_->client();
    httplib::Headers h;
    if (!key.empty()) h.emplace("Idempotency-Key", key);
    const auto r = c.Post("/v1/jobs", h, body, "application/json");
    EXPECT_TRUE(r);
    if (!r) return "";
    EXPECT_EQ(r->status, expect) << r->body;
    return json::parse(r->body).value("id", "");
  }
  json status(const std::string& id) {
    auto c = server_->client();
    const auto r = c.Get("/v1/jobs/" + id);
    if (!r || r->status != 200) return json{{"status", "unreachable"}};
    return json::parse(r->body);
  }
  // Polls until the job reaches one of `states` (bounded: 5 minutes).
  json wait_for(const std::string& id, const std::set<std::string>& states) {
    json s;
    for (int i = 0; i < 3000; ++i) {
      s = status(id);
      if (states.count(s.value("status", ""))) return s;
      std::this_thread::sleep_for(100ms);
    }
    ADD_FAILURE() << "job " << id << " never reached the expected state; last: " << s.dump();
    return s;
  }
  json wait_done(const std::string& id) { return wait_for(id, {"succeeded", "gates_failed", "failed", "cancelled"}); }

  TempDir dir_{"serve"};
  fs::path data_ = dir_ / "data";
  fs::path token_file_ = dir_ / "token";
  std::unique_ptr<Server> server_;
};

// Sends raw request headers (no body) and returns the first response bytes, waiting at most 10 s:
// the server's own body read timeout is 30 s, so an answer proves it did not wait for the body.
std::string raw_request(int port, const std::string& head) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::string out;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      ::send(fd, head.data(), head.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(head.size())) {
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n > 0) out.assign(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return out;
}

std::vector<fs::path> files_below(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir));
  return out;
}

}  // namespace

TEST_F(Serve, RefusesUnauthenticatedAndOversizedBeforeReadingTheBody) {
  start({"--max-body-mb", "1"});
  const std::string huge = "Content-Type: application/json\r\nContent-Length: 100000000000\r\n";
  std::string r = raw_request(server_->port(), "POST /v1/jobs HTTP/1.1\r\nHost: x\r\n" + huge + "\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 401", 0), 0u) << r;
  r = raw_request(server_->port(), "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer wrong-token-0123456789\r\n" + huge + "\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 401", 0), 0u) << r;
  r = raw_request(server_->port(), "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + kToken + "\r\n" + huge + "\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 413", 0), 0u) << r;
  // 2 MiB declared against a 1 MiB limit, with Expect: 100-continue: refused instead of "100 Continue".
  r = raw_request(server_->port(), "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + kToken +
                                       "\r\nExpect: 100-continue\r\nContent-Type: application/json\r\nContent-Length: 2097152\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 413", 0), 0u) << r;

  auto anon = server_->client(false);
  const auto g = anon.Get("/v1/jobs/0123456789abcdef0123456789abcdef");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->status, 401);
  EXPECT_EQ(g->get_header_value("WWW-Authenticate").rfind("Bearer", 0), 0u);
  const auto h = anon.Get("/healthz");  // health and metrics are public by design
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, 200);
  EXPECT_EQ(json::parse(h->body)["status"], "ok");
  const auto m = anon.Get("/metrics");
  ASSERT_TRUE(m);
  EXPECT_NE(m->body.find("meshprep_http_rejected_total{reason=\"unauthorized\"} 3"), std::string::npos) << m->body;
  EXPECT_NE(m->body.find("meshprep_http_rejected_total{reason=\"too_large\"} 2"), std::string::npos) << m->body;
}

TEST_F(Serve, FiftyJobsFromEightClientsAllFinishOnce) {
  start({"--workers", "2"});
  constexpr int kClients = 8, kJobs = 50;
  std::vector<std::vector<std::string>> ids(kClients);
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&, c] {
      auto cli = server_->client();
      for (int j = c; j < kJobs; j += kClients) {
        const auto r = cli.Post("/v1/jobs", job_json("box.stl"), "application/json");
        if (r && r->status == 202) ids[c].push_back(json::parse(r->body)["id"]);
      }
    });
  }
  for (auto& t : clients) t.join();
  std::set<std::string> unique;
  for (const auto& v : ids) unique.insert(v.begin(), v.end());
  ASSERT_EQ(unique.size(), std::size_t{kJobs});
  for (const auto& id : unique) {
    const json s = wait_done(id);
    EXPECT_EQ(s["status"], "succeeded") << s.dump();
    EXPECT_EQ(s["exit_code"], 0);
    EXPECT_EQ(s["attempts"], 1);  // run exactly once
    EXPECT_EQ(s["artifacts"].size(), 3u);
  }
  auto cli = server_->client(false);
  const std::string metrics = cli.Get("/metrics")->body;
  // Prometheus text format: every sample line is `name{labels} value`.
  static const std::regex sample(R"(^[a-zA-Z_:][a-zA-Z0-9_:]*(\{[a-zA-Z_]+="[^"]*"(,[a-zA-Z_]+="[^"]*")*\})? [-+0-9.eE]+(Inf)?$)");
  std::map<std::string, double> values;
  std::istringstream lines(metrics);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    EXPECT_TRUE(std::regex_match(line, sample)) << line;
    const auto space = line.rfind(' ');
    values[line.substr(0, space)] = std::stod(line.substr(space + 1));
  }
  EXPECT_EQ(values["meshprep_jobs{state=\"succeeded\"}"], kJobs);
  EXPECT_EQ(values["meshprep_jobs{state=\"queued\"}"], 0);
  EXPECT_EQ(values["meshprep_queue_length"], 0);
  EXPECT_EQ(values["meshprep_workers"], 2);
  EXPECT_EQ(values["meshprep_jobs_submitted_total"], kJobs);
  EXPECT_EQ(values["meshprep_job_duration_seconds_count"], kJobs);
  EXPECT_EQ(values["meshprep_job_duration_seconds_bucket{le=\"+Inf\"}"], kJobs);
  EXPECT_LE(values["meshprep_job_duration_seconds_bucket{le=\"0.1\"}"], values["meshprep_job_duration_seconds_bucket{le=\"1\"}"]);
  // Each job has its own folder with exactly its three outputs.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "state/jobs"), fs::directory_iterator()), kJobs);
}

TEST_F(Serve, KillNineMidJobRequeuesAndKeepsFinishedJobs) {
  write_big_mesh();
  start({"--workers", "1"});
  const std::string small = post_json(job_json("box.stl"));
  ASSERT_EQ(wait_done(small)["status"], "succeeded");
  const std::string big = post_json(long_job_json());
  ASSERT_EQ(wait_for(big, {"running", "succeeded"})["status"], "running") << "the long job finished before the kill";
  server_->kill9();

  server_->start();
  const json s = wait_done(big);
  EXPECT_EQ(s["status"], "succeeded") << s.dump();
  EXPECT_EQ(s["attempts"], 2);  // the interrupted attempt, then the one that finished
  // Only the finished attempt's outputs are there: no temp file, nothing of the killed attempt.
  auto out = files_below(dir_ / "state/jobs" / big / "out");
  std::sort(out.begin(), out.end());
  EXPECT_EQ(out, (std::vector<fs::path>{"out/report.html", "out/report.json", "out/result.stl"}));
  // The job finished before the kill is still there with its report.
  auto c = server_->client();
  const auto rep = c.Get("/v1/jobs/" + small + "/report");
  ASSERT_TRUE(rep);
  ASSERT_EQ(rep->status, 200);
  EXPECT_EQ(json::parse(rep->body)["topology"]["faces"], 108);
  EXPECT_EQ(status(small)["status"], "succeeded");
}

TEST_F(Serve, KillNineWithoutAttemptsLeftFailsWithAReason) {
  write_big_mesh();
  start({"--workers", "1", "--max-attempts", "1"});
  const std::string big = post_json(long_job_json());
  ASSERT_EQ(wait_for(big, {"running", "succeeded"})["status"], "running");
  server_->kill9();
  server_->start();
  const json s = wait_done(big);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_EQ(s["exit_code"], 4);
  EXPECT_NE(s["error"]["message"].get<std::string>().find("server stopped"), std::string::npos) << s.dump();
  EXPECT_TRUE(s["artifacts"].empty());
  EXPECT_TRUE(files_below(dir_ / "state/jobs" / big / "out").empty());  // no partial artifact
}

// --job-timeout-s (issue 21: a job had no deadline, and a cancelled one held its worker for 41 s
// in the quality report's self-intersection search, which now stops at the cancellation too): a
// job past it ends `failed` with exit 5 and a reason, leaves no outputs, and the worker takes
// the next job.
TEST_F(Serve, JobPastItsDeadlineFailsWithExitFive) {
  write_big_mesh();
  start({"--workers", "1", "--job-timeout-s", "0.2"});
  const std::string big = post_json(job_json("big.stl", R"([{"type": "clean"}, {"type": "clean"}, {"type": "clean"}, {"type": "clean"}])"));
  const json s = wait_done(big);
  EXPECT_EQ(s["status"], "failed") << s.dump();
  EXPECT_EQ(s["exit_code"], 5) << s.dump();
  EXPECT_NE(s.dump().find("job-timeout-s"), std::string::npos) << s.dump();
  EXPECT_TRUE(files_below(dir_ / "state/jobs" / big / "out").empty());
  const std::string small = post_json(job_json("box.stl", "[]"));
  EXPECT_NE(wait_done(small)["status"], "");  // the worker is free again (a tiny job may pass or time out)
}

TEST_F(Serve, CancelQueuedAndRunningJobs) {
  write_big_mesh();
  start({"--workers", "1"});
  const std::string running = post_json(long_job_json());
  const std::string queued = post_json(job_json("box.stl"));
  auto c = server_->client();
  auto r = c.Delete("/v1/jobs/" + queued);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(json::parse(r->body)["status"], "cancelled");  // queued -> cancelled at once

  ASSERT_EQ(wait_for(running, {"running", "succeeded"})["status"], "running");
  r = c.Delete("/v1/jobs/" + running);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 202);
  const json s = wait_done(running);
  EXPECT_EQ(s["status"], "cancelled");
  EXPECT_TRUE(s["exit_code"].is_null());
  EXPECT_TRUE(s["artifacts"].empty());
  EXPECT_TRUE(files_below(dir_ / "state/jobs" / running / "out").empty());
  EXPECT_EQ(status(queued)["status"], "cancelled");  // never ran
  r = c.Delete("/v1/jobs/" + running);
  EXPECT_EQ(r->status, 200);  // DELETE is idempotent: still cancelled
  EXPECT_EQ(json::parse(r->body)["status"], "cancelled");
  const std::string done = post_json(job_json("box.stl"));
  ASSERT_EQ(wait_done(done)["status"], "succeeded");
  r = c.Delete("/v1/jobs/" + done);
  EXPECT_EQ(r->status, 409);  // finished: nothing to cancel, outputs kept
  EXPECT_EQ(status(done)["artifacts"].size(), 3u);
  EXPECT_EQ(c.Delete("/v1/jobs/0123456789abcdef0123456789abcdef")->status, 404);
}

TEST_F(Serve, PathEscapesAreRefusedWithTheirPointer) {
  write_text(dir_ / "secret.stl", read_text(data_ / "box.stl"));
  fs::create_symlink(dir_ / "secret.stl", data_ / "link.stl");  // a symlink out of the data root
  start();
  auto c = server_->client();
  const auto refused_at = [&](const std::string& body, const std::string& pointer) {
    const auto r = c.Post("/v1/jobs", body, "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << body;
    const json e = json::parse(r->body)["error"];
    bool found = false;
    for (const auto& d : e.value("errors", json::array())) found = found || d["pointer"] == pointer;
    EXPECT_TRUE(found) << r->body;
  };
  refused_at(job_json("../secret.stl"), "/input/path");
  refused_at(job_json((dir_ / "secret.stl").string()), "/input/path");
  refused_at(job_json("link.stl"), "/input/path");
  refused_at(job_json("box.stl", R"([{"type": "clean"}])", "{}", "../../escape.stl"), "/output/mesh");
  refused_at(R"({"version": 1, "input": "box.stl", "reference": "../secret.stl", "stages": [],
                 "output": {"mesh": "a.stl", "report": "a.json"}})", "/reference");

  // Uploads: a part's file name must be a plain name, and the job may read only its uploads.
  httplib::MultipartFormDataItems items = {{"job", job_json("../x.stl"), "", "application/json"},
                                           {"mesh", read_text(data_ / "box.stl"), "x.stl", "application/octet-stream"}};
  auto r = c.Post("/v1/jobs", items);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("/input/path"), std::string::npos) << r->body;
  items = {{"job", job_json("x.stl"), "", "application/json"},
           {"mesh", read_text(data_ / "box.stl"), "../x.stl", "application/octet-stream"}};
  r = c.Post("/v1/jobs", items);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400) << r->body;
  EXPECT_TRUE(files_below(dir_ / "state/incoming").empty());  // refused uploads leave nothing

  // Artifacts: only the job's own listed files.
  const std::string id = post_json(job_json("box.stl"));
  ASSERT_EQ(wait_done(id)["status"], "succeeded");
  EXPECT_EQ(c.Get("/v1/jobs/" + id + "/artifacts/result.stl")->status, 200);
  EXPECT_EQ(c.Get("/v1/jobs/" + id + "/artifacts/..%2F..%2F..%2Fqueue.sqlite")->status, 404);
  EXPECT_EQ(c.Get("/v1/jobs/" + id + "/artifacts/queue.sqlite")->status, 404);
  EXPECT_EQ(c.Get("/v1/jobs/" + id + "/artifacts/../../queue.sqlite")->status, 404);
}

// Bytes that are not UTF-8 (issue 21: an uploaded Latin-1 mesh left its job `running` for ever,
// and such a spec answered 500): the upload's job succeeds with the name read as Latin-1, the
// spec is refused with 400 and its message shows the byte escaped.
TEST_F(Serve, Latin1UploadSucceedsAndASpecThatIsNotUtf8Is400) {
  start();
  auto c = server_->client();
  const std::string facet =
      "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n"
      "facet normal 0 0 1\n outer loop\n  vertex 1 0 0\n  vertex 1 1 0\n  vertex 0 1 0\n endloop\nendfacet\n";
  httplib::MultipartFormDataItems items = {{"job", job_json("latin.stl"), "", "application/json"},
                                           {"mesh", "solid Geh\xe4use\n" + facet + "endsolid Geh\xe4use\n", "latin.stl",
                                            "application/octet-stream"}};
  auto r = c.Post("/v1/jobs", items);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string id = json::parse(r->body)["id"];
  ASSERT_EQ(wait_done(id)["status"], "succeeded");
  const auto report = c.Get("/v1/jobs/" + id + "/report");
  ASSERT_TRUE(report);
  EXPECT_EQ(json::parse(report->body)["input"]["region_names"], json::array({"Geh\xc3\xa4use"}));

  std::string spec = job_json("box.stl");
  spec.insert(spec.find('{') + 1, "\"name\": \"Geh\xe4use\", ");
  r = c.Post("/v1/jobs", spec, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400) << r->body;
  EXPECT_NE(json::parse(r->body).dump().find("\\\\xE4"), std::string::npos) << r->body;
}

TEST_F(Serve, IdempotencyKeyReturnsTheSameJob) {
  start();
  const std::string a = post_json(job_json("box.stl"), 202, "ci-build-42");
  const std::string b = post_json(job_json("box.stl"), 200, "ci-build-42");
  const std::string c = post_json(job_json("box.stl"), 202, "ci-build-43");
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(wait_done(a)["status"], "succeeded");
  EXPECT_EQ(wait_done(c)["status"], "succeeded");
  EXPECT_EQ(post_json(job_json("box.stl"), 200, "ci-build-42"), a);  // also after it finished
}

TEST_F(Serve, SubmitWaitReturnsTheJobExitCodeAndDownloadsOutputs) {
  start();
  TempDir client("serve_client");
  fs::create_directories(client / "meshes");
  meshprep::io::write_mesh(meshprep::test::box({0, 0, 0}, {2, 1, 1}, 3), client / "meshes/part.stl");
  write_text(client / "ok.json", job_json("meshes/part.stl", R"([{"type": "clean"}])", R"({"closed": true})"));
  write_text(client / "bad.json", job_json("meshes/part.stl", R"([{"type": "clean"}])", R"({"min_angle_deg": 60})"));
  const std::string base = kBin + " submit --server " + server_->url() + " --token-file " + token_file_.string() +
                           " --wait --poll-interval 0.1 ";
  auto r = run_command(base + (client / "ok.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  json summary = json::parse(r.out);
  EXPECT_EQ(summary["status"], "succeeded");
  EXPECT_EQ(summary["outputs"].size(), 3u);
  // Outputs land where `meshprep run` would have written them.
  const json report = json::parse(read_text(client / "out/report.json"));
  EXPECT_EQ(report["topology"]["faces"], 108);
  EXPECT_GT(fs::file_size(client / "out/result.stl"), 84u);

  r = run_command(base + (client / "bad.json").string() + " --output-dir " + (client / "elsewhere").string());
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;  // gates failed
  summary = json::parse(r.out);
  EXPECT_EQ(summary["status"], "gates_failed");
  ASSERT_EQ(summary["gates_failed"].size(), 1u);
  EXPECT_EQ(summary["gates_failed"][0]["name"], "min_angle_deg");
  // The 2x1x1 box in 3x3 cells: the 2/3 x 1/3 cells split into triangles with a smallest angle atan(1/2).
  EXPECT_NEAR(summary["gates_failed"][0]["value"].get<double>(), std::atan(0.5) * 180 / M_PI, 1e-4);  // float32 STL
  EXPECT_TRUE(fs::exists(client / "elsewhere/out/report.json"));

  write_text(dir_ / "wrong_token", "not-the-token-0123456789\n");
  r = run_command(kBin + " submit --server " + server_->url() + " --token-file " + (dir_ / "wrong_token").string() +
                  " --wait " + (client / "ok.json").string());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;  // refused: 401
}
