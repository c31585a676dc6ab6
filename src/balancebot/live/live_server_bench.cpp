// The loop side's cost of LiveServer::publish: a copy into a preallocated
// slot, independent of how many clients read (the server thread does the rest).
#include "balancebot/live/live_server.hpp"
#include "balancebot/live/ws_test_client.hpp"

#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

namespace {

using bb::live::LiveServer;

std::unique_ptr<LiveServer> bench_server() {
  bb::live::LiveOptions o;
  o.publish_slots = 4096;
  o.poll_period_ms = 1;
  o.client_queue_frames = 4096;
  auto s = std::make_unique<LiveServer>(o, std::vector<bb::live::ChannelSpec>{{"/telemetry", "T", R"({"type":"object"})"}});
  s->start();
  return s;
}

/// Keeps the ring from filling: every 1024 messages, waits (untimed) for the
/// server thread to drain it, so each timed publish takes the copy path.
void drain(benchmark::State& state, LiveServer& s, std::int64_t i) {
  if (i % 1024 != 0) return;
  state.PauseTiming();
  while (s.queued() != 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
  state.ResumeTiming();
}

/// Readers: `n` WebSocket clients subscribed to /telemetry, reading on threads.
struct Readers {
  std::vector<std::unique_ptr<bb::live::test::WsClient>> clients;
  std::vector<std::thread> threads;
  std::atomic<bool> stop{false};
  std::atomic<long> frames{0};
  Readers(LiveServer& s, int n) {
    for (int k = 0; k < n; ++k) {
      clients.push_back(std::make_unique<bb::live::test::WsClient>(s.port(), "/"));
      clients.back()->send_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
    }
    while (n > 0 && !s.has_subscribers(1)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    for (auto& c : clients)
      threads.emplace_back([this, &c] {
        while (!stop) {
          auto f = c->recv(50);
          if (f && f->opcode == 2) ++frames;
        }
      });
  }
  ~Readers() {
    stop = true;
    for (auto& t : threads) t.join();
  }
};

void BM_LivePublish(benchmark::State& state) {
  auto s = bench_server();
  Readers readers(*s, static_cast<int>(state.range(1)));
  const std::string payload(static_cast<std::size_t>(state.range(0)), 'x');
  std::int64_t i = 0;
  for (auto _ : state) {
    drain(state, *s, i++);
    benchmark::DoNotOptimize(s->publish(1, static_cast<std::uint64_t>(i), payload));
  }
  state.counters["dropped"] = static_cast<double>(s->stats().dropped_ring_full);
  state.SetLabel(std::to_string(state.range(1)) + " subscribed clients");
}
BENCHMARK(BM_LivePublish)->Args({128, 0})->Args({1024, 0})->Args({1024, 3});

/// A telemetry-like row formatted straight into the slot (snprintf included).
void BM_LivePublishWithFormattedRow(benchmark::State& state) {
  auto s = bench_server();
  std::int64_t i = 0;
  double t = 0;
  for (auto _ : state) {
    drain(state, *s, i++);
    t += 0.01;
    benchmark::DoNotOptimize(s->publish_with(1, static_cast<std::uint64_t>(t * 1e9), [&](char* buf, std::size_t cap) {
      const int n = std::snprintf(buf, cap, R"({"t":%.6f,"theta":%.9g,"theta_dot":%.9g,"phi":%.9g,"u_left":%.9g,"u_right":%.9g})",
                                  t, 0.01 * t, -0.2, 3.0 * t, 0.1, 0.1);
      return n < 0 ? cap + 1 : static_cast<std::size_t>(n);
    }));
  }
}
BENCHMARK(BM_LivePublishWithFormattedRow);

/// The drop path: the ring is full (server thread not draining fast enough).
void BM_LivePublishRingFull(benchmark::State& state) {
  bb::live::LiveOptions o;
  o.publish_slots = 1;
  o.poll_period_ms = 100;
  LiveServer s(o, {{"/telemetry", "T", R"({"type":"object"})"}});  // not started: nothing drains
  s.publish(1, 0, "{}");
  for (auto _ : state) benchmark::DoNotOptimize(s.publish(1, 0, "{}"));
}
BENCHMARK(BM_LivePublishRingFull);

}  // namespace
