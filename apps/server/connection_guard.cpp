#include "connection_guard.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <list>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace cloudcurves::server {

namespace {

using Clock = std::chrono::steady_clock;

Clock::duration seconds(double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); }

// Set by close_after_response on the thread that runs the handler, which is the connection's.
thread_local bool t_close_requested = false;

enum class Phase {
  idle,     // waiting for the first byte of a request
  headers,  // reading the request line and headers
  busy,     // reading the body, handling, answering
};

struct Connection {
  socket_t fd;
  std::string client;  // the peer's address, without the port
  Phase phase = Phase::idle;
  Clock::time_point since = Clock::now();  // of the phase
  std::atomic<bool> evicted{false};
  Connection(socket_t f, std::string c) : fd(f), client(std::move(c)) {}
};

std::string address_text(const sockaddr_storage& a, int* port) {
  char text[INET6_ADDRSTRLEN] = "";
  if (a.ss_family == AF_INET) {
    const auto& in = reinterpret_cast<const sockaddr_in&>(a);
    inet_ntop(AF_INET, &in.sin_addr, text, sizeof text);
    if (port) *port = ntohs(in.sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto& in = reinterpret_cast<const sockaddr_in6&>(a);
    inet_ntop(AF_INET6, &in.sin6_addr, text, sizeof text);
    if (port) *port = ntohs(in.sin6_port);
  }
  return text;
}

std::string peer_address(socket_t fd, int* port = nullptr) {
  sockaddr_storage a{};
  socklen_t n = sizeof a;
  if (getpeername(fd, reinterpret_cast<sockaddr*>(&a), &n) != 0) return {};
  return address_text(a, port);
}

// Waits for `events` on `fd` until `deadline`, in short slices so that `give_up` (the server
// stopping, the connection evicted) is noticed soon. True when the socket is ready (or failed: the
// next call says how).
bool wait_for(socket_t fd, short events, Clock::time_point deadline, const std::function<bool()>& give_up) {
  for (;;) {
    if (give_up && give_up()) return false;
    const auto left = deadline - Clock::now();
    if (left <= Clock::duration::zero()) return false;
    const auto slice = std::min<Clock::duration>(left, std::chrono::milliseconds(100));
    pollfd p{fd, events, 0};
    const int r = poll(&p, 1, static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(slice).count()) + 1);
    if (r > 0) return true;
    if (r < 0 && errno != EINTR) return false;
  }
}

// A connection's byte stream for cpp-httplib's request parser, with the deadlines of the phase the
// request is in. One per connection, kept across its requests (pipelined bytes stay buffered).
class GuardedStream : public httplib::Stream {
 public:
  GuardedStream(socket_t fd, const ConnectionLimits& limits, const Connection& connection,
                const std::atomic<socket_t>& listener)
      : fd_(fd), limits_(limits), connection_(connection), listener_(listener) {}

  // Waits up to the idle timeout for the next request's first byte.
  bool wait_for_request() {
    if (begin_ < end_) return true;
    return wait_for(fd_, POLLIN, Clock::now() + seconds(limits_.idle_timeout_s), [this] { return stopping(); });
  }
  void start_request() {
    in_headers_ = true;
    header_bytes_ = 0;
    read_deadline_ = Clock::now() + seconds(limits_.header_timeout_s);
    answering_ = false;
  }
  void start_body() {
    in_headers_ = false;
    read_deadline_ = Clock::now() + seconds(limits_.body_timeout_s);
  }
  // A read or write failed (deadline, stall, size, eviction): the connection is not reusable.
  bool broken() const { return broken_; }

  bool is_readable() const override {
    return begin_ < end_ || wait_for(fd_, POLLIN, read_until(), [this] { return stopping(); });
  }
  bool is_writable() const override { return wait_for(fd_, POLLOUT, write_until(), nullptr); }

  ssize_t read(char* ptr, std::size_t size) override {
    while (begin_ == end_) {
      if (!is_readable()) return fail();
      const ssize_t n = recv(fd_, buffer_, sizeof buffer_, MSG_DONTWAIT);
      if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) continue;
      if (n <= 0) return n == 0 ? 0 : fail();
      begin_ = 0;
      end_ = static_cast<std::size_t>(n);
    }
    const std::size_t n = std::min(size, end_ - begin_);
    if (in_headers_) {
      if (header_bytes_ + n > limits_.max_header_bytes) return fail();
      header_bytes_ += n;
    }
    std::memcpy(ptr, buffer_ + begin_, n);
    begin_ += n;
    return static_cast<ssize_t>(n);
  }

  // Writes what the socket takes now (cpp-httplib calls again for the rest).
  ssize_t write(const char* ptr, std::size_t size) override {
    if (!answering_) {
      answering_ = true;
      write_deadline_ = Clock::now() + seconds(limits_.response_timeout_s);
    }
    for (;;) {
      if (!is_writable()) return fail();
      const ssize_t n = send(fd_, ptr, size, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) continue;
      return n < 0 ? fail() : n;
    }
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override { ip = peer_address(fd_, &port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t n = sizeof a;
    ip.clear();
    if (getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &n) == 0) ip = address_text(a, &port);
  }
  socket_t socket() const override { return fd_; }

 private:
  bool stopping() const { return listener_ == INVALID_SOCKET || connection_.evicted; }
  Clock::time_point read_until() const { return std::min(read_deadline_, Clock::now() + seconds(limits_.stall_timeout_s)); }
  Clock::time_point write_until() const {
    const auto stall = Clock::now() + seconds(limits_.stall_timeout_s);
    return answering_ ? std::min(write_deadline_, stall) : stall;
  }
  ssize_t fail() {
    broken_ = true;
    return -1;
  }

  socket_t fd_;
  const ConnectionLimits& limits_;
  const Connection& connection_;
  const std::atomic<socket_t>& listener_;
  char buffer_[4096];
  std::size_t begin_ = 0, end_ = 0;
  bool in_headers_ = false;
  std::size_t header_bytes_ = 0;
  Clock::time_point read_deadline_ = Clock::now();
  bool answering_ = false;
  Clock::time_point write_deadline_ = Clock::now();
  bool broken_ = false;
};

// After an answer that leaves request bytes unread: stop sending, and read what the client still
// sends for a moment before closing, so that the client reads the answer instead of a reset.
void linger(socket_t fd, Clock::duration at_most) {
  shutdown(fd, SHUT_WR);
  const auto until = Clock::now() + at_most;
  char sink[4096];
  std::size_t drained = 0;
  while (drained < (16u << 20) && wait_for(fd, POLLIN, until, nullptr)) {
    const ssize_t n = recv(fd, sink, sizeof sink, 0);
    if (n <= 0) break;
    drained += static_cast<std::size_t>(n);
  }
}

// A short answer written straight to the socket, for connections refused before any request is read.
void refuse(socket_t fd, int status, const char* reason, const std::string& message) {
  const std::string body = "{\"error\": \"" + message + "\", \"status\": " + std::to_string(status) + "}";
  const std::string answer = "HTTP/1.1 " + std::to_string(status) + " " + reason +
                             "\r\nContent-Type: application/json\r\nConnection: close\r\nContent-Length: " +
                             std::to_string(body.size()) + "\r\n\r\n" + body;
  if (wait_for(fd, POLLOUT, Clock::now() + std::chrono::seconds(1), nullptr))
    (void)!send(fd, answer.data(), answer.size(), MSG_NOSIGNAL);
  linger(fd, std::chrono::milliseconds(200));  // short: this connection cannot be evicted
}

// cpp-httplib's accept loop hands each connection to this queue. Like httplib::ThreadPool, but
// while connections wait for a thread it asks for room (make_room): when one arrives, and each
// time a thread takes one and others still wait.
class ConnectionPool : public httplib::TaskQueue {
 public:
  ConnectionPool(std::size_t threads, std::function<void()> make_room) : make_room_(std::move(make_room)), free_(threads) {
    for (std::size_t i = 0; i < threads; ++i) threads_.emplace_back([this] { work(); });
  }
  ~ConnectionPool() override { shutdown(); }

  void enqueue(std::function<void()> fn) override {
    bool full;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      jobs_.push_back(std::move(fn));
      full = jobs_.size() > free_;
    }
    wake_.notify_one();
    if (full) make_room_();
  }

  void shutdown() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stop_) return;
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : threads_) t.join();
  }

 private:
  void work() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
      if (jobs_.empty()) return;  // stopping, and nothing left
      std::function<void()> job = std::move(jobs_.front());
      jobs_.pop_front();
      --free_;
      // Still more connections than free threads: room again, or those behind this one would
      // wait for the slow connections ahead of them in the queue, one after another.
      const bool full = jobs_.size() > free_;
      lock.unlock();
      if (full) make_room_();
      job();
      lock.lock();
      ++free_;
    }
  }

  std::function<void()> make_room_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  std::size_t free_;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace

struct GuardedHttpServer::Registry {
  std::mutex mutex;
  std::list<Connection> open;

  using Entry = std::list<Connection>::iterator;

  // Registers a connection from `client`; at the client's limit, first evicts its connection that
  // has waited longest. False when the limit is reached by connections all being answered.
  bool admit(socket_t fd, const std::string& client, std::size_t limit, Entry& entry) {
    std::lock_guard<std::mutex> lock(mutex);
    const auto held = static_cast<std::size_t>(std::count_if(open.begin(), open.end(), [&](const Connection& c) {
      return c.client == client && !c.evicted;
    }));
    if (held >= limit && !evict_locked(&client)) return false;
    open.emplace_front(fd, client);
    entry = open.begin();
    return true;
  }

  void set_phase(Entry entry, Phase phase) {
    std::lock_guard<std::mutex> lock(mutex);
    entry->phase = phase;
    entry->since = Clock::now();
  }

  // Unregistered before the socket is closed, so an eviction never shuts a reused descriptor.
  void remove(Entry entry) {
    std::lock_guard<std::mutex> lock(mutex);
    open.erase(entry);
  }

  bool evict_oldest_waiting() {
    std::lock_guard<std::mutex> lock(mutex);
    return evict_locked(nullptr);
  }

 private:
  // The connection (of `client`, or any) that has waited longest for a request: its reads end now.
  bool evict_locked(const std::string* client) {
    Connection* oldest = nullptr;
    for (Connection& c : open) {
      if (c.phase == Phase::busy || c.evicted || (client && c.client != *client)) continue;
      if (!oldest || c.since < oldest->since) oldest = &c;
    }
    if (!oldest) return false;
    oldest->evicted = true;
    shutdown(oldest->fd, SHUT_RD);  // wakes its thread's poll
    return true;
  }
};

GuardedHttpServer::GuardedHttpServer(const ConnectionLimits& limits)
    : limits_(limits), registry_(std::make_unique<Registry>()) {
  limits_.threads = std::max(4, limits_.threads);
  limits_.max_requests = std::max<std::size_t>(1, limits_.max_requests);
  limits_.max_connections_per_client = std::max<std::size_t>(1, limits_.max_connections_per_client);
  new_task_queue = [this] {
    return new ConnectionPool(static_cast<std::size_t>(limits_.threads), [this] { registry_->evict_oldest_waiting(); });
  };
}

GuardedHttpServer::~GuardedHttpServer() = default;

void GuardedHttpServer::close_listener() {
  const socket_t listener = svr_sock_.exchange(INVALID_SOCKET);
  if (listener == INVALID_SOCKET) return;
  shutdown(listener, SHUT_RDWR);  // wakes the accept loop
  close(listener);
}

void GuardedHttpServer::close_after_response(httplib::Response& res) {
  res.set_header("Connection", "close");
  t_close_requested = true;
}

bool GuardedHttpServer::process_and_close_socket(socket_t sock) {
  const std::string client = peer_address(sock);
  Registry::Entry entry;
  if (!registry_->admit(sock, client, limits_.max_connections_per_client, entry)) {
    refuse(sock, 503, "Service Unavailable",
           "too many connections from " + client + " (at most " + std::to_string(limits_.max_connections_per_client) + ")");
  } else {
    GuardedStream stream(sock, limits_, *entry, svr_sock_);
    t_close_requested = false;
    for (std::size_t n = 1; n <= limits_.max_requests && svr_sock_ != INVALID_SOCKET; ++n) {
      registry_->set_phase(entry, Phase::idle);
      if (!stream.wait_for_request()) break;
      registry_->set_phase(entry, Phase::headers);
      stream.start_request();
      bool client_closes = false;
      const bool ok = process_request(stream, n == limits_.max_requests, client_closes, [&](httplib::Request&) {
        registry_->set_phase(entry, Phase::busy);
        stream.start_body();
      });
      if (!ok || client_closes || t_close_requested || stream.broken()) break;
    }
    if (t_close_requested) {
      registry_->set_phase(entry, Phase::idle);  // evictable while it lingers
      linger(sock, std::chrono::seconds(2));
    }
    t_close_requested = false;
    registry_->remove(entry);
  }
  shutdown(sock, SHUT_RDWR);
  close(sock);
  return true;
}

}  // namespace cloudcurves::server
