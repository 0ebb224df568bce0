// What `cloudcurves serve` refuses in a request's content (apps/server/request_params.h,
// request_form.h, request_log.h): unknown JSON members, values out of range (quoted as sent),
// paths and queries that are not UTF-8, and paths that would write to the terminal in --log.
#include "support/serve_fixture.h"

#include <algorithm>

using namespace cloudcurves::test;
namespace srv = cloudcurves::server;

TEST_F(Serve, UnknownMembersAreRefusedByName) {
  start();
  // A misspelt key was a job or a curve with defaults.
  expect_error(post("/api/features", R"({"sigmaa": 2})"), 400, "/sigmaa", "unknown member \"sigmaa\"");
  expect_error(post("/api/curves", R"({"vertices": [[1, 2, 3]], "direction": [0, 0, -1], "gama": 1})"), 400, "/gama",
               "gama");
  expect_error(put("/api/curves/c1", R"({"mood": "smooth"})"), 400, "/mood");
  expect_error(post("/api/project", R"({"rays": [{"p": [1, 2, 3], "n": [0, 0, -1], "q": 1}]})"), 400, "/rays/0/q");
  expect_error(post("/api/project", R"({"rays": [], "methd": "paper"})"), 400, "/methd");
  expect_error(post("/api/project", R"({"camera": {"view": [], "fov": 60}, "pixels": []})"), 400, "/camera/fov");
  expect_error(put("/api/design", R"({"polylines": [{"vertices": [[1, 1, 1]], "direction": [0, 0, -1], "degre": 2}]})"),
               400, "/polylines/0/degre");
  expect_error(put("/api/design", R"({"polyline": []})"), 400, "/polyline");
  // The key is a JSON pointer token ("/" is "~1", "~" is "~0") and is quoted as JSON, control characters escaped.
  expect_error(post("/api/features", R"({"a/b~c": 1})"), 400, "/a~1b~0c");
  const auto r = post("/api/features", "{\"x\\u001b[2J\": 1}");
  expect_error(r, 400, "", "\\u001b");
  EXPECT_EQ(r->body.find('\x1b'), std::string::npos);
  // Members that would be silently ignored beside another.
  expect_error(post("/api/project", R"({"rays": [], "pixels": []})"), 400, "/rays", "not both");
  expect_error(post("/api/curves", R"({"vertices": [[1, 1, 1]], "direction": [0, 0, -1], "directions": [[0, 0, -1]]})"),
               400, "/direction", "not both");
  expect_error(post("/api/curves", R"({"vertices": [], "pixels": []})"), 400, "/pixels", "not both");
  expect_error(post("/api/curves", R"({"camera": {}})"), 400, "/camera", "pixels");
  // Nothing was started or stored.
  expect_error(client().Get("/api/features/jobs/1"), 404);
  EXPECT_EQ(body(client().Get("/api/curves"))["curves"].size(), 0u);
  // What the API itself writes is accepted back: a design with its "cloud", a job's parameters.
  ASSERT_EQ(post("/api/curves", R"({"vertices": [[10, 10, 5], [50, 30, 5]], "direction": [0, 0, -1]})")->status, 201);
  const auto design = client().Get("/api/design");
  ASSERT_TRUE(body(design).contains("cloud"));
  EXPECT_EQ(put("/api/design", design->body)->status, 200);
  EXPECT_EQ(post("/api/features", body(client().Get("/api/features"))["defaults"].dump())->status, 202);
}

TEST_F(Serve, RangeErrorsQuoteTheValueSent) {
  start();
  expect_error(post("/api/curves", R"({"degree": 100})"), 400, "/degree", "100 is outside [1, 15]");
  expect_error(post("/api/curves", R"({"degree": 18446744073709551615})"), 400, "/degree",
               "18446744073709551615 is outside [1, 15]");
  expect_error(post("/api/curves", R"({"degree": -3})"), 400, "/degree", "-3 is outside [1, 15]");
  expect_error(post("/api/curves", R"({"gamma": 1.5})"), 400, "/gamma", "1.5 is outside [0, 1]");
  expect_error(post("/api/features", R"({"neighbours": 1000})"), 400, "/neighbours", "1000 is outside [7, 200]");
  expect_error(post("/api/features", R"({"sigma_factor": 1e6})"), 400, "/sigma_factor", "1000000.0 is outside [0.01, 100]");
  expect_error(post("/api/features", R"({"angle_deg": 180})"), 400, "/angle_deg", "180 is outside [0, 180)");
  // Values that were accepted and gave nothing: slabs thinner than the points are apart, a
  // threshold no curvature reaches, a minimum length no line has.
  expect_error(post("/api/features", R"({"slice_spacings": 1e-9})"), 400, "/slice_spacings", "1e-09 is outside [0.5, 100]");
  expect_error(post("/api/features", R"({"slice_spacings": 500})"), 400, "/slice_spacings", "500 is outside [0.5, 100]");
  expect_error(post("/api/features", R"({"sigma": 1e300})"), 400, "/sigma", "1e+300 is outside [0, 10]");
  expect_error(post("/api/features", R"({"min_length_spacings": 1e9})"), 400, "/min_length_spacings",
               "1000000000.0 is outside [0, 1000]");
  expect_error(client().Get("/api/features/jobs/1"), 404);  // nothing was started
  // The bounds themselves are in.
  EXPECT_EQ(post("/api/features", R"({"slice_spacings": 0.5, "min_length_spacings": 1000, "sigma": 10})")->status, 202);
}

TEST_F(Serve, PathsAndQueriesThatAreNotUtf8AreBadRequests) {
  start();
  for (const char* target : {"/%ff", "/%c0%af", "/api/%ff", "/api/curves/%ed%a0%80", "/api/field?name=%ff",
                             "/api/export?format=%fe", "/api/points?max=%c3", "/?%ff=1"}) {
    const std::string answer =
        raw_request(port_, std::string("GET ") + target + " HTTP/1.1\r\n" + host_and_token() + "Connection: close\r\n\r\n");
    const int status = RawClient::status_of(answer);
    EXPECT_TRUE(status == 400 || status == 404) << target << ": " << answer.substr(0, answer.find("\r\n"));
    expect_error_body(RawClient::body_of(answer));  // still a JSON error, valid UTF-8
  }
  // UTF-8 itself is fine.
  expect_error(client().Get("/api/field?name=%C3%A9"), 404, "", "\xc3\xa9");
}

TEST_F(Serve, TheLogEscapesWhatThePathWouldWriteToTheTerminal) {
  srv::ServerOptions o;
  o.log_requests = true;
  start(o);
  testing::internal::CaptureStderr();
  // ESC [2J clears the screen; a line break starts a fake log line.
  RawClient c(port_);
  ASSERT_TRUE(c.send("GET /x%1b[2J%0aGET%20/api/design%20-%3e%20200%7f HTTP/1.1\r\n" + host_and_token() +
                     "Connection: close\r\n\r\n"));
  c.read_answer();
  ASSERT_TRUE(c.closed_within());  // the line is written before the connection closes
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_TRUE(std::none_of(log.begin(), log.end() - 1, [](char c) { return (c >= 0 && c < 0x20) || c == 0x7f; })) << log;
  EXPECT_EQ(log, "GET /x%1B[2J%0AGET%20/api/design%20->%20200%7F -> 404\n");
}

TEST_F(Serve, FaultsPointWhereTheyAreInTheDocument) {
  start();
  // Vertices without directions: the curve lacks a member (it said /directions, which is not there).
  expect_error(post("/api/curves", R"({"vertices": [[1, 2, 3], [4, 5, 6]]})"), 400, "", "missing member \"directions\"");
  EXPECT_EQ(body(post("/api/curves", R"({"vertices": [[1, 2, 3], [4, 5, 6]]})"))["path"], "");
  expect_error(put("/api/design", R"({"polylines": [{"vertices": [[1, 2, 3]]}]})"), 400, "/polylines/0", "directions");
  // The camera at the top of a DESIGN.json serves its pixel polylines: a fault in it is at
  // /camera, where it is in the document, not under the polyline that used it.
  const auto r = put("/api/design", R"({"camera": {"view": [1], "projection": [], "viewport": []},
                                        "polylines": [{"pixels": [[1, 1], [2, 2]]}]})");
  expect_error(r, 400, "/camera/view", "16 numbers");
}
