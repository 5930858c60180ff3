// hybridloc-ptu: parses the command line, wires SocketCanBus (or the in-process simulated drives over
// a socketpair) under CanopenPanTilt, runs the commands and maps the outcome to an exit code.
#include "ptu.h"

#include <sys/time.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hybridloc/base/math.h"
#include "hybridloc/hal/canopen_pan_tilt.h"
#include "hybridloc/hal/socketcan_bus.h"
#include "hybridloc/sim/sim_cia402_drive.h"
#include "sim_pan_tilt.h"
#include "tracing_can_bus.h"

namespace hybridloc::tools {

namespace {

constexpr std::uint32_t kCommandTimeoutMs = 15000;
constexpr double kPositionToleranceRad = 0.1 * kPi / 180.0;        // read-back vs target after a move
constexpr std::uint64_t kSimEpochUs = 1700000000ull * 1000000ull;  // stamps of simulated traces
// Command-line ranges: checked before any conversion to an integer count of ms or us.
constexpr double kMaxTraceS = 86400.0;        // one day
constexpr double kMaxRebootDelayMs = 600000;  // ten minutes
constexpr double kMaxAngleDeg = 360.0;        // a goto target beyond a turn is a typing error

void usage(std::FILE* err) {
  std::fprintf(
      err,
      "usage: hybridloc-ptu [--bus IFACE | --sim] [--trace FILE] COMMAND [COMMAND ...]\n"
      "  enable | disable | goto PAN_DEG TILT_DEG | home | status | trace SECONDS\n"
      "  --bus IFACE   SocketCAN interface (default can0)\n"
      "  --sim         simulated drives (pan node 5, tilt node 6) in this process\n"
      "  --trace FILE  candump log of every frame ('-' = stdout)\n"
      "  --sim-reboot-tilt MS  (--sim) reboot the simulated tilt drive MS ms into the first move\n"
      "ranges: PAN_DEG TILT_DEG in [-360, 360] (then the drive limits), trace SECONDS in [0, 86400],\n"
      "  --sim-reboot-tilt MS in [0, 600000]\n"
      "       hybridloc-ptu --help | -h | --version\n");
}

struct Command {
  std::string name;
  double a = 0.0;
  double b = 0.0;
};

// The drive loop: one service round (and a simulator step in --sim).
struct Session {
  hal::CanopenPanTilt* pt = nullptr;  // the CANopen detail is printed by `status`
  std::function<void()> round;
  std::function<std::uint64_t()> now_ms;
  std::function<void()> move_started;  // --sim fault injection hook (may be empty)
};

int exit_for(const hal::PanTiltStatus& s) {
  switch (s.state) {
    case hal::PanTiltState::kNoResponse:
      return kPtuNoAnswer;
    case hal::PanTiltState::kFault:
      return kPtuFault;
    case hal::PanTiltState::kBusOff:
    case hal::PanTiltState::kBusLost:
      return kPtuNoInterface;
    default:
      return kPtuOk;
  }
}

bool wait_idle(Session& s) {
  const std::uint64_t deadline = s.now_ms() + kCommandTimeoutMs;
  while (s.now_ms() < deadline) {
    s.round();
    if (!s.pt->busy()) return true;
  }
  return false;
}

void print_status(std::FILE* out, const hal::CanopenPanTilt& pt) {
  const hal::PanTiltStatus& s = pt.status();
  std::fprintf(out, "state: %s\n", hal::pan_tilt_state_name(s.state));
  const char* names[hal::kPanTiltAxes] = {"pan", "tilt"};
  for (std::size_t i = 0; i < hal::kPanTiltAxes; ++i) {
    const hal::PanTiltAxisStatus& a = s.axes[i];
    const hal::CanopenAxisStatus& c = pt.canopen_axis(static_cast<hal::PanTiltAxis>(i));
    std::fprintf(out, "%s: node %u position %.2f deg (%d counts) drive '%s' statusword 0x%04X heartbeat %s\n",
                 names[i], c.node, a.position_rad * 180.0 / kPi, c.position_counts,
                 hal::cia402::drive_state_name(c.drive_state), c.statusword,
                 c.heartbeat_ok ? "ok" : "missing");
  }
}

int report_failure(std::FILE* err, const hal::PanTiltStatus& s) {
  std::fprintf(err, "hybridloc-ptu: %s: %s\n", hal::pan_tilt_state_name(s.state),
               s.message[0] != '\0' ? s.message : status_message(s.error));
  return exit_for(s);
}

// Runs rounds until both read-back positions are within kPositionToleranceRad of the targets (the
// final 0x6064 read of a move may still be under way when the axes report ready).
bool wait_position(Session& s, const double target_rad[hal::kPanTiltAxes]) {
  for (int i = 0; i < 500; ++i) {
    const hal::PanTiltStatus& st = s.pt->status();
    if (std::fabs(st.axes[0].position_rad - target_rad[0]) <= kPositionToleranceRad &&
        std::fabs(st.axes[1].position_rad - target_rad[1]) <= kPositionToleranceRad) {
      return true;
    }
    s.round();
  }
  return false;
}

int run_commands(Session& s, const std::vector<Command>& commands, std::FILE* out, std::FILE* err) {
  hal::CanopenPanTilt& pt = *s.pt;
  bool enabled = false;
  bool connected = false;
  // Communication only (configuration, NMT start, SDO reads): never Enable Operation.
  auto ensure_connected = [&]() -> int {
    if (connected || enabled) return kPtuOk;
    if (pt.connect() != Status::kOk) return report_failure(err, pt.status());
    if (!wait_idle(s)) {
      std::fprintf(err, "hybridloc-ptu: bring-up did not finish in %u ms\n", kCommandTimeoutMs);
      return kPtuNoAnswer;
    }
    if (pt.status().state != hal::PanTiltState::kDisabled) return report_failure(err, pt.status());
    connected = true;
    return kPtuOk;
  };
  auto ensure_enabled = [&]() -> int {
    if (enabled) return kPtuOk;
    if (pt.enable() != Status::kOk) return report_failure(err, pt.status());
    if (!wait_idle(s)) {
      std::fprintf(err, "hybridloc-ptu: bring-up did not finish in %u ms\n", kCommandTimeoutMs);
      return kPtuNoAnswer;
    }
    if (pt.status().state != hal::PanTiltState::kReady) return report_failure(err, pt.status());
    enabled = true;
    connected = true;
    return kPtuOk;
  };
  for (const Command& c : commands) {
    if (c.name == "trace") {
      const std::uint64_t end = s.now_ms() + static_cast<std::uint64_t>(c.a * 1000.0);
      while (s.now_ms() < end) s.round();
      continue;
    }
    const bool comms_only = c.name == "status" || c.name == "disable";
    const int rc = comms_only ? ensure_connected() : ensure_enabled();
    if (rc != kPtuOk) return rc;
    if (c.name == "enable") {
      std::fprintf(out, "enabled\n");
    } else if (c.name == "disable") {
      if (pt.disable() != Status::kOk) return report_failure(err, pt.status());  // controlword Shutdown only
      wait_idle(s);
      enabled = false;
      if (pt.status().state != hal::PanTiltState::kDisabled) return report_failure(err, pt.status());
      std::fprintf(out, "disabled\n");
    } else if (c.name == "status") {
      for (int i = 0; i < 120; ++i) s.round();  // fresh read-backs and heartbeats
      print_status(out, pt);
    } else if (c.name == "goto" || c.name == "home") {
      const std::uint32_t failed_before = pt.status().counters.moves_failed;
      double target_rad[hal::kPanTiltAxes] = {c.a * kPi / 180.0, c.b * kPi / 180.0};
      if (c.name == "home") {  // the tool runs the default configuration
        const hal::CanopenPanTiltConfig config;
        target_rad[0] = config.axes[0].home_rad;
        target_rad[1] = config.axes[1].home_rad;
      }
      const Status st = c.name == "home" ? pt.home() : pt.move_to(target_rad[0], target_rad[1]);
      if (st == Status::kOk && s.move_started) s.move_started();
      if (st == Status::kOutOfRange || st == Status::kNonFiniteInput) {
        const hal::AxisLimits p = pt.limits(hal::PanTiltAxis::kPan);
        const hal::AxisLimits t = pt.limits(hal::PanTiltAxis::kTilt);
        std::fprintf(
            err,
            "hybridloc-ptu: target %.2f/%.2f deg outside the limits pan [%.1f, %.1f] tilt [%.1f, %.1f] deg\n",
            c.a, c.b, p.min_rad * 180 / kPi, p.max_rad * 180 / kPi, t.min_rad * 180 / kPi,
            t.max_rad * 180 / kPi);
        return kPtuRefused;
      }
      if (st != Status::kOk) return report_failure(err, pt.status());
      if (!wait_idle(s)) {
        std::fprintf(err, "hybridloc-ptu: move did not finish in %u ms\n", kCommandTimeoutMs);
        return kPtuNoAnswer;
      }
      const hal::PanTiltStatus& ps = pt.status();
      if (ps.state != hal::PanTiltState::kReady) return report_failure(err, ps);
      // A drive that rebooted (or failed) mid-move is brought up again and reports ready: the move
      // still failed.
      if (ps.error != Status::kOk || ps.counters.moves_failed != failed_before) {
        std::fprintf(err, "hybridloc-ptu: move failed: %s\n",
                     ps.message[0] != '\0' ? ps.message : status_message(ps.error));
        return kPtuFault;
      }
      if (!wait_position(s, target_rad)) {
        std::fprintf(
            err, "hybridloc-ptu: move ended at pan %.2f deg tilt %.2f deg, not at the target %.2f/%.2f deg\n",
            ps.axes[0].position_rad * 180.0 / kPi, ps.axes[1].position_rad * 180.0 / kPi,
            target_rad[0] * 180.0 / kPi, target_rad[1] * 180.0 / kPi);
        return kPtuFault;
      }
      std::fprintf(out, "at pan %.2f deg tilt %.2f deg\n", ps.axes[0].position_rad * 180.0 / kPi,
                   ps.axes[1].position_rad * 180.0 / kPi);
    }
  }
  return kPtuOk;
}

bool parse_number(const char* s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(*v);
}

std::uint64_t wall_us() {
  timeval tv{};
  gettimeofday(&tv, nullptr);
  return static_cast<std::uint64_t>(tv.tv_sec) * 1000000ull + static_cast<std::uint64_t>(tv.tv_usec);
}

}  // namespace

int run_ptu(int argc, char** argv, std::FILE* out, std::FILE* err) {
  std::string iface = "can0";
  bool sim = false;
  double reboot_tilt_ms = -1.0;  // < 0: no injected reboot
  std::string trace_path;
  std::vector<Command> commands;
  for (int i = 1; i < argc;
       ++i) {  // --help or -h anywhere (`hybridloc-ptu goto --help` too); --version: main.cpp
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      usage(out);
      return kPtuOk;
    }
  }
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto need = [&](int n) { return i + n < argc; };
    if (arg == "--bus" && need(1)) {
      iface = argv[++i];
    } else if (arg == "--sim") {
      sim = true;
    } else if (arg == "--sim-reboot-tilt" && need(1)) {
      if (!parse_number(argv[++i], &reboot_tilt_ms) || reboot_tilt_ms < 0 ||
          reboot_tilt_ms > kMaxRebootDelayMs) {
        std::fprintf(err, "hybridloc-ptu: --sim-reboot-tilt needs milliseconds in [0, %.0f]\n",
                     kMaxRebootDelayMs);
        return kPtuUsage;
      }
    } else if (arg == "--trace" && need(1)) {
      trace_path = argv[++i];
    } else if (arg == "enable" || arg == "disable" || arg == "home" || arg == "status") {
      commands.push_back({arg});
    } else if (arg == "goto" && need(2)) {
      Command c{arg};
      if (!parse_number(argv[i + 1], &c.a) || !parse_number(argv[i + 2], &c.b) ||
          std::fabs(c.a) > kMaxAngleDeg || std::fabs(c.b) > kMaxAngleDeg) {
        std::fprintf(err, "hybridloc-ptu: goto needs two angles in degrees in [-360, 360]\n");
        return kPtuUsage;
      }
      i += 2;
      commands.push_back(c);
    } else if (arg == "trace" && need(1)) {
      Command c{arg};
      if (!parse_number(argv[i + 1], &c.a) || c.a < 0 || c.a > kMaxTraceS) {
        std::fprintf(err, "hybridloc-ptu: trace needs a duration in seconds in [0, %.0f]\n", kMaxTraceS);
        return kPtuUsage;
      }
      ++i;
      commands.push_back(c);
    } else {
      std::fprintf(err, "hybridloc-ptu: unknown or incomplete argument '%s'\n", arg.c_str());
      usage(err);
      return kPtuUsage;
    }
  }
  if (commands.empty()) {
    usage(err);
    return kPtuUsage;
  }
  std::FILE* trace = nullptr;
  if (!trace_path.empty()) {
    trace = trace_path == "-" ? out : std::fopen(trace_path.c_str(), "w");
    if (trace == nullptr) {
      std::fprintf(err, "hybridloc-ptu: cannot write %s\n", trace_path.c_str());
      return kPtuUsage;
    }
  }
  // Lost trace lines are a failure: a trace is only worth something whole.
  bool trace_failed = false;
  auto close_trace = [&]() {
    if (trace == nullptr) return;
    if (std::ferror(trace) != 0 || std::fflush(trace) != 0) trace_failed = true;
    if (trace != out && std::fclose(trace) != 0) trace_failed = true;
    trace = nullptr;
  };

  hal::SocketCanBus bus;
  Session session;
  int rc = kPtuOk;
  if (sim) {
    firmware::SimPanTiltError wiring = firmware::SimPanTiltError::kNone;
    const std::unique_ptr<sim::SimCanBus> sim_bus = firmware::wire_sim_pan_tilt(bus, 0, &wiring);
    if (!sim_bus) {
      if (wiring == firmware::SimPanTiltError::kSocketpair) {
        std::fprintf(err, "hybridloc-ptu: socketpair failed\n");
      } else {
        std::fprintf(err, "hybridloc-ptu: cannot adopt the simulated bus: %s\n", bus.last_message());
      }
      close_trace();
      return kPtuNoInterface;
    }
    hal::ManualClock clock;
    TracingCanBus traced(bus, clock, kSimEpochUs, "sim0", trace);
    auto pt = std::make_unique<hal::CanopenPanTilt>(traced, clock);
    session.pt = pt.get();
    std::uint64_t reboot_at_us = 0;
    bool reboot_armed = false;
    if (reboot_tilt_ms >= 0) {
      session.move_started = [&]() {
        if (reboot_at_us != 0) return;  // the first move only
        reboot_at_us = clock.now_us() + static_cast<std::uint64_t>(reboot_tilt_ms * 1000.0) + 1;
        reboot_armed = true;
      };
    }
    session.round = [&]() {
      (void)pt->service(0);  // a bus failure shows in pt->status(), which every command checks
      if (reboot_armed && clock.now_us() >= reboot_at_us) {
        reboot_armed = false;
        sim_bus->drive(firmware::kSimTiltNode)->reboot(clock.now_us());
      }
      sim_bus->step(clock.now_us());
      clock.advance_us(1000);
    };
    session.now_ms = [&]() { return clock.now_us() / 1000; };
    rc = run_commands(session, commands, out, err);
  } else {
    const Status s = bus.open(iface.c_str());
    if (s != Status::kOk) {
      std::fprintf(err, "hybridloc-ptu: cannot open CAN interface '%s': %s\n", iface.c_str(),
                   bus.last_message());
      close_trace();
      return kPtuNoInterface;
    }
    hal::MonotonicClock clock;
    TracingCanBus traced(bus, clock, wall_us() - clock.now_us(), iface.c_str(), trace);
    auto pt = std::make_unique<hal::CanopenPanTilt>(traced, clock);
    session.pt = pt.get();
    session.round = [&]() { (void)pt->service(5); };  // failures show in pt->status()
    session.now_ms = [&]() { return clock.now_us() / 1000; };
    rc = run_commands(session, commands, out, err);
  }
  close_trace();
  if (trace_failed) {
    std::fprintf(err, "hybridloc-ptu: writing the trace to %s failed: frames were lost\n",
                 trace_path.c_str());
    return rc != kPtuOk ? rc : kPtuOutput;
  }
  if (std::fflush(out) != 0 || std::ferror(out) != 0) {
    std::fprintf(err, "hybridloc-ptu: writing to standard output failed\n");
    return rc != kPtuOk ? rc : kPtuOutput;
  }
  return rc;
}

}  // namespace hybridloc::tools
