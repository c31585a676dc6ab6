// balancebot_live_demo: the live server (src/balancebot/live/) with a
// synthetic 100 Hz stream, until the runtime's tick loop publishes the real
// telemetry. It plays the loop's part exactly as the runtime will: publishes
// from one thread through LiveServer::publish_with, drains parameter changes
// and client messages each tick, reads motion capture with MocapInput::poll(0).
// Used by tests/live_protocol_test.sh and docs/live.md's worked example.
//
// stderr, first line: "live: URL" (the token is in the URL). stdout: one line
// per event the loop saw ("param NAME V...", "client TOPIC PAYLOAD",
// "mocap x y psi"), flushed at once.
#include "balancebot/live/live_server.hpp"
#include "balancebot/live/mocap.hpp"
#include "balancebot/live/token.hpp"

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

constexpr const char* kTelemetrySchema = R"js({"type":"object","title":"balancebot.Telemetry (demo)","properties":{
"t":{"type":"number","description":"s"},"theta":{"type":"number","description":"rad"},
"theta_dot":{"type":"number","description":"rad/s"},"phi":{"type":"number","description":"rad"},
"u_left":{"type":"number"},"u_right":{"type":"number"},"tick":{"type":"integer"}}})js";

constexpr const char* kPoseSchema = R"js({"type":"object","title":"balancebot.MocapPose","properties":{
"t":{"type":"number","description":"arrival time, s"},"x":{"type":"number","description":"m"},
"y":{"type":"number","description":"m"},"psi":{"type":"number","description":"rad"},
"relay_time_us":{"type":"integer"}}})js";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"balancebot live server demo: a synthetic telemetry stream over the Foxglove WebSocket protocol"};
  std::string listen;
  int port = 0;
  double rate_hz = 100.0;
  long count = 0;
  double duration_s = 0.0;
  std::string record;
  std::string mocap_udp;
  std::string mocap_serial;
  std::size_t max_message_bytes = 64 * 1024;
  double idle_timeout_s = 30.0;
  app.add_option("--live", port, "loopback port (0: any free port)")->check(CLI::Range(0, 65535));
  app.add_option("--listen", listen, "ADDR:PORT to bind instead (a non-loopback address needs the token everywhere)");
  app.add_option("--rate", rate_hz, "messages per second on /telemetry")->check(CLI::Range(1.0, 1000.0));
  app.add_option("--count", count, "stop after this many /telemetry messages (0: no limit)")->check(CLI::NonNegativeNumber);
  app.add_option("--duration", duration_s, "stop after this many seconds (0: no limit)")->check(CLI::NonNegativeNumber);
  app.add_option("--record", record, "append every /telemetry payload published, one per line, to FILE");
  app.add_option("--mocap-udp", mocap_udp, "read motion-capture frames from UDP ADDR:PORT");
  app.add_option("--mocap-serial", mocap_serial, "read motion-capture frames from a serial device (57600 baud)");
  app.add_option("--max-message-bytes", max_message_bytes, "largest client message answered (4x: closed)");
  app.add_option("--idle-timeout", idle_timeout_s, "close a connection silent this long [s]");
  CLI11_PARSE(app, argc, argv);

  try {
    bb::live::LiveOptions opt;
    opt.port = static_cast<std::uint16_t>(port);
    if (!listen.empty()) {
      const auto a = bb::live::parse_listen_address(listen);
      opt.address = a.address;
      opt.port = a.port;
    }
    opt.name = "balancebot live demo";
    opt.max_message_bytes = max_message_bytes;
    opt.idle_timeout_s = idle_timeout_s;
    opt.client_topics = {{"/cmd/drive", true}, {"/ui/note", false}};

    using bb::live::ParameterType;
    std::vector<bb::live::ParameterSpec> params = {
        {"demo.amplitude_rad", ParameterType::float64, {0.1}, 0.0, 0.5, 0},
        {"demo.frequency_hz", ParameterType::float64, {0.5}, 0.01, 10.0, 0},
        {"demo.enabled", ParameterType::boolean, {1.0}, 0.0, 1.0, 0},
        {"demo.gains", ParameterType::float64_array, {1.0, 0.5, 0.0}, 0.0, 100.0, 3},
    };
    // The caller's own rule, checked off the loop thread: a sine above a
    // quarter of the publish rate would alias into nonsense on the plot.
    const double rate = rate_hz;
    auto validator = [rate](const bb::live::ParameterValue& v) -> std::string {
      if (v.name == "demo.frequency_hz" && v.values[0] > rate / 4.0)
        return "must be at most a quarter of the publish rate (" + std::to_string(rate / 4.0) + " Hz)";
      return {};
    };
    bb::live::LiveServer server(opt, {{"/telemetry", "balancebot.Telemetry", kTelemetrySchema},
                                      {"/pose/mocap", "balancebot.MocapPose", kPoseSchema}},
                                params, validator);
    std::optional<bb::live::MocapInput> mocap;
    if (!mocap_udp.empty()) {
      const auto a = bb::live::parse_listen_address(mocap_udp);
      mocap = bb::live::MocapInput::open_udp(a.address, a.port);
    } else if (!mocap_serial.empty()) {
      mocap = bb::live::MocapInput::open_serial(mocap_serial);
    }
    server.start();
    std::cerr << "live: " << server.url() << std::endl;
    if (mocap && !mocap_udp.empty()) std::cerr << "mocap: udp port " << mocap->port() << std::endl;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);

    std::ofstream rec;
    if (!record.empty()) {
      rec.open(record, std::ios::app);
      if (!rec) throw std::runtime_error("cannot write " + record);
    }
    double amplitude = 0.1, frequency = 0.5;
    bool enabled = true;
    const auto period = std::chrono::duration<double>(1.0 / rate_hz);
    const auto t0 = std::chrono::steady_clock::now();
    auto next = t0;
    long tick = 0;
    std::optional<double> last_mocap_arrival;
    bool mocap_present = false;
    while (!g_stop && (count == 0 || tick < count)) {
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (duration_s > 0 && t >= duration_s) break;

      bb::live::ParameterChange pc;
      while (server.poll_parameter_change(pc)) {
        const std::string name = pc.name;
        if (name == "demo.amplitude_rad") amplitude = pc.values[0];
        if (name == "demo.frequency_hz") frequency = pc.values[0];
        if (name == "demo.enabled") enabled = pc.values[0] != 0.0;
        std::printf("param %s", pc.name);
        for (std::uint32_t i = 0; i < pc.count; ++i) std::printf(" %.17g", pc.values[i]);
        std::printf("\n");
        std::fflush(stdout);
      }
      bb::live::ClientMessage cm;
      while (server.poll_client_message(cm)) {
        std::printf("client %s %.*s\n", opt.client_topics[cm.topic_index].topic.c_str(), static_cast<int>(cm.size),
                    cm.payload);
        std::fflush(stdout);
      }
      if (mocap) {
        const bool present = mocap->truth().has_value();
        if (mocap_present && !present) {
          std::printf("mocap absent\n");  // stalled stream or tracking lost
          std::fflush(stdout);
        }
        mocap_present = present;
      }
      if (mocap && mocap->poll(0) > 0 && mocap->latest()) {
        const auto& p = *mocap->latest();
        if (!last_mocap_arrival || *last_mocap_arrival != p.arrival_s) {
          last_mocap_arrival = p.arrival_s;
          char buf[256];
          const int n = std::snprintf(buf, sizeof buf, R"({"t":%.6f,"x":%.6f,"y":%.6f,"psi":%.6f,"relay_time_us":%u})",
                                      p.arrival_s, p.x_m, p.y_m, p.psi_rad, p.relay_time_us);
          server.publish(2, static_cast<std::uint64_t>(p.arrival_s * 1e9), std::string_view(buf, static_cast<std::size_t>(n)));
          std::printf("mocap %.6f %.6f %.6f %s\n", p.x_m, p.y_m, p.psi_rad, mocap->truth() ? "valid" : "absent");
          std::fflush(stdout);
        }
      }

      // The tick's telemetry: written straight into the ring slot.
      const double theta = enabled ? amplitude * std::sin(2.0 * M_PI * frequency * t) : 0.0;
      const double theta_dot = enabled ? amplitude * 2.0 * M_PI * frequency * std::cos(2.0 * M_PI * frequency * t) : 0.0;
      const double phi = 0.5 * t;
      const double u = -1.2 * theta;
      std::size_t written = 0;
      const char* slot = nullptr;
      const bool sent = server.publish_with(1, static_cast<std::uint64_t>(t * 1e9), [&](char* buf, std::size_t cap) {
        const int n = std::snprintf(buf, cap,
                                    R"({"t":%.6f,"theta":%.9g,"theta_dot":%.9g,"phi":%.9g,"u_left":%.9g,"u_right":%.9g,"tick":%ld})",
                                    t, theta, theta_dot, phi, u, u, tick);
        written = n < 0 ? cap + 1 : static_cast<std::size_t>(n);
        slot = buf;
        return written;
      });
      if (rec && sent && slot != nullptr) rec << std::string_view(slot, written) << std::endl;  // test aid, not loop code
      ++tick;
    }
    if (rec) rec.flush();
    const auto st = server.stats();
    std::fprintf(stderr,
                 "stats: published %llu, dropped (ring full) %llu, frames sent %llu, dropped (slow client) %llu, "
                 "clients %llu, refused %llu, protocol errors %llu\n",
                 static_cast<unsigned long long>(st.published), static_cast<unsigned long long>(st.dropped_ring_full),
                 static_cast<unsigned long long>(st.frames_sent),
                 static_cast<unsigned long long>(st.frames_dropped_slow_client),
                 static_cast<unsigned long long>(st.clients_total), static_cast<unsigned long long>(st.http_refused),
                 static_cast<unsigned long long>(st.protocol_errors));
    if (mocap)
      std::fprintf(stderr, "mocap: frames %llu, checksum errors %llu, skipped bytes %llu\n",
                   static_cast<unsigned long long>(mocap->counters().frames),
                   static_cast<unsigned long long>(mocap->counters().checksum_errors),
                   static_cast<unsigned long long>(mocap->counters().skipped_bytes));
    server.stop();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "balancebot_live_demo: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
