#include "hybridloc/hal/lms2xx_scanner.h"

#include "hybridloc/base/math.h"
#include "hybridloc/hal/deadline.h"

namespace hybridloc::hal {

namespace {

constexpr double kRadPerCdeg = kPi / 18000.0;

lms2xx::Mode baud_mode(std::uint32_t baud) {
  switch (baud) {
    case 19200:
      return lms2xx::Mode::kBaud19200;
    case 38400:
      return lms2xx::Mode::kBaud38400;
    case 500000:
      return lms2xx::Mode::kBaud500000;
    default:
      break;
  }
  return lms2xx::Mode::kBaud9600;
}

void add(lms2xx::ParserCounters& a, const lms2xx::ParserCounters& b) {
  a.telegrams += b.telegrams;
  a.acks += b.acks;
  a.naks += b.naks;
  a.crc_errors += b.crc_errors;
  a.bad_length += b.bad_length;
  a.truncated += b.truncated;
  a.garbage_bytes += b.garbage_bytes;
}

}  // namespace

Lms2xxScanner::Lms2xxScanner(SerialPort& port, const Clock& clock, const Lms2xxConfig& config)
    : port_(port), clock_(clock), config_(config) {
  if (config.path != nullptr) {
    for (std::size_t i = 0; i + 1 < kSerialPathCapacity && config.path[i] != '\0'; ++i)
      path_[i] = config.path[i];
  }
  config_.path = path_;
}

Lms2xxCounters Lms2xxScanner::counters() const {
  Lms2xxCounters c = counters_;
  lms2xx::ParserCounters p = parser_base_;
  add(p, parser_.counters());
  c.crc_errors = p.crc_errors;
  c.truncated = p.truncated;
  c.bad_length = p.bad_length;
  c.garbage_bytes = p.garbage_bytes;
  return c;
}

Status Lms2xxScanner::note(Status s) {
  if (s == Status::kTimeout) ++counters_.timeouts;
  if (s == Status::kDeviceUnavailable) {
    ++counters_.disconnects;
    streaming_ = false;
    port_.close();
  }
  status_ = s;
  return s;
}

void Lms2xxScanner::reset_stream() {
  add(parser_base_, parser_.counters());
  parser_.reset();
  rx_pos_ = rx_len_ = 0;
}

Status Lms2xxScanner::start() {
  streaming_ = false;
  if (!serial_baud_supported(config_.target_baud) ||
      !lms2xx::variant_supported(config_.angle_deg, config_.resolution_cdeg) || path_[0] == '\0') {
    ++counters_.start_failures;
    status_ = Status::kInvalidArgument;
    return status_;
  }
  const Status s = bring_up();
  if (s != Status::kOk) {
    ++counters_.start_failures;
    return note(s);
  }
  streaming_ = true;
  ++counters_.starts;
  status_ = Status::kOk;
  return status_;
}

Status Lms2xxScanner::bring_up() {
  if (!port_.is_open()) {
    HL_TRY(port_.open(path_, kLmsPowerUpBaud));
    if (was_open_) ++counters_.reopens;
    was_open_ = true;
  }
  HL_TRY(find_baud());
  lms2xx::Request variant;
  variant.kind = lms2xx::RequestKind::kSetVariant;
  variant.angle_deg = config_.angle_deg;
  variant.resolution_cdeg = config_.resolution_cdeg;
  lms2xx::Reply reply;
  HL_TRY(transact(variant, lms2xx::kReplyVariant, config_.reply_timeout_ms, &reply));
  const Result<lms2xx::VariantReply> v = lms2xx::decode_variant_reply(reply);
  if (!v.ok()) return v.status();
  if (!v->accepted || v->angle_deg != config_.angle_deg || v->resolution_cdeg != config_.resolution_cdeg) {
    ++counters_.refused;
    return Status::kDeviceFault;
  }
  if (port_.baud() != config_.target_baud) {
    HL_TRY(change_mode(baud_mode(config_.target_baud)));
    HL_TRY(port_.set_baud(config_.target_baud));
    reset_stream();
    HL_TRY(status_request());  // verify: the unit answers at the new speed
  }
  return change_mode(lms2xx::Mode::kStreamAllValues);
}

Status Lms2xxScanner::find_baud() {
  const std::uint32_t candidates[] = {port_.baud(), kLmsPowerUpBaud, config_.target_baud,
                                      500000,       38400,           19200};
  Status last = Status::kTimeout;
  for (std::size_t i = 0; i < sizeof(candidates) / sizeof(candidates[0]); ++i) {
    bool seen = false;
    for (std::size_t j = 0; j < i; ++j) seen = seen || candidates[j] == candidates[i];
    if (seen) continue;
    if (port_.baud() != candidates[i]) HL_TRY(port_.set_baud(candidates[i]));
    HL_TRY(port_.flush());
    reset_stream();
    ++counters_.baud_probes;
    last = status_request();
    if (last == Status::kOk || last == Status::kDeviceUnavailable || last == Status::kIoError) return last;
  }
  return last;
}

Status Lms2xxScanner::status_request() {
  lms2xx::Request request;
  request.kind = lms2xx::RequestKind::kRequestStatus;
  lms2xx::Reply reply;
  return transact(request, lms2xx::kReplyStatus, config_.reply_timeout_ms, &reply);
}

Status Lms2xxScanner::change_mode(lms2xx::Mode mode) {
  lms2xx::Request request;
  request.kind = lms2xx::RequestKind::kChangeMode;
  request.mode = mode;
  lms2xx::Reply reply;
  HL_TRY(transact(request, lms2xx::kReplyChangeMode, config_.mode_timeout_ms, &reply));
  const Result<lms2xx::ModeChangeReply> m = lms2xx::decode_mode_change_reply(reply);
  if (!m.ok()) return m.status();
  if (!m->accepted) {
    ++counters_.refused;
    return Status::kDeviceFault;
  }
  return Status::kOk;
}

Status Lms2xxScanner::transact(const lms2xx::Request& request, std::uint8_t reply_command,
                               std::uint32_t timeout_ms, lms2xx::Reply* reply) {
  std::uint8_t bytes[16];
  const Result<std::size_t> n = lms2xx::encode_request(request, bytes);
  if (!n.ok()) return n.status();
  const Result<std::size_t> w =
      port_.write(Span<const std::uint8_t>(bytes, n.value()), config_.write_timeout_ms);
  if (!w.ok()) return w.status();
  const std::uint64_t deadline_us = clock_.now_us() + static_cast<std::uint64_t>(timeout_ms) * 1000u;
  bool acked = false;
  for (;;) {
    lms2xx::Event ev;
    const Status s = next_event(deadline_us, &ev);
    if (s != Status::kOk) {
      if (s == Status::kTimeout) ++counters_.timeouts;
      return s;
    }
    if (ev.kind == lms2xx::EventKind::kNak && !acked) {
      ++counters_.naks;
      return Status::kProtocolError;
    }
    if (ev.kind == lms2xx::EventKind::kAck) {
      acked = true;
      continue;
    }
    if (ev.kind != lms2xx::EventKind::kTelegram) continue;
    const Result<lms2xx::Reply> r = lms2xx::split_reply(ev.telegram);
    if (acked && r.ok() && r->command == reply_command) {
      *reply = r.value();
      return Status::kOk;
    }
    ++counters_.other_telegrams;  // e.g. scans streamed by a unit that was already streaming
  }
}

Status Lms2xxScanner::next_event(std::uint64_t deadline_us, lms2xx::Event* event) {
  for (;;) {
    const lms2xx::Step step = parser_.feed(Span<const std::uint8_t>(rx_ + rx_pos_, rx_len_ - rx_pos_));
    rx_pos_ += step.consumed;
    if (step.event) {
      *event = step.event;
      return Status::kOk;
    }
    rx_pos_ = rx_len_ = 0;  // everything was consumed
    const std::uint64_t now_us = clock_.now_us();
    if (now_us >= deadline_us) return Status::kTimeout;
    std::uint32_t wait_ms = static_cast<std::uint32_t>(remaining_ms(now_us, deadline_us));
    const bool pending = parser_.buffered_bytes() > 0;
    if (pending && config_.inter_byte_gap_ms < wait_ms) wait_ms = config_.inter_byte_gap_ms;
    const Result<std::size_t> r = port_.read(Span<std::uint8_t>(rx_, sizeof(rx_)), wait_ms);
    if (r.ok()) {
      rx_len_ = r.value();
      continue;
    }
    if (r.status() != Status::kTimeout) return r.status();
    if (pending) parser_.end_of_burst();  // the line went quiet inside a candidate: truncated
  }
}

Status Lms2xxScanner::fill(const lms2xx::Scan& decoded, LaserScan* scan) {
  if (decoded.count > kLaserMaxBeams) return Status::kCapacityExceeded;
  scan->stamp_us = clock_.now_us();
  scan->sequence = ++sequence_;
  scan->first_angle_rad = -0.5 * config_.angle_deg * 100.0 * kRadPerCdeg;
  scan->step_rad = config_.resolution_cdeg * kRadPerCdeg;
  scan->count = decoded.count;
  scan->device_status = decoded.status.raw;
  for (std::uint16_t i = 0; i < decoded.count; ++i) {
    const lms2xx::ScanValue& v = decoded.values[i];
    scan->range_mm[i] = v.range_mm;
    scan->code[i] = v.code == lms2xx::RangeCode::kValid         ? BeamCode::kValid
                    : v.code == lms2xx::RangeCode::kBeyondRange ? BeamCode::kBeyondRange
                                                                : BeamCode::kNoValue;
  }
  return Status::kOk;
}

Status Lms2xxScanner::read_scan(LaserScan* scan, std::uint32_t timeout_ms) {
  if (scan == nullptr) return Status::kInvalidArgument;
  if (!streaming_) return status_ == Status::kOk ? Status::kDeviceUnavailable : status_;
  const std::uint32_t expected = lms2xx::variant_value_count(config_.angle_deg, config_.resolution_cdeg);
  const std::uint64_t deadline_us = clock_.now_us() + static_cast<std::uint64_t>(timeout_ms) * 1000u;
  for (;;) {
    lms2xx::Event ev;
    const Status s = next_event(deadline_us, &ev);
    if (s != Status::kOk) return note(s);
    if (ev.kind != lms2xx::EventKind::kTelegram) continue;  // stray ACK / NAK
    const Result<lms2xx::Reply> r = lms2xx::split_reply(ev.telegram);
    if (!r.ok() || r->command != lms2xx::kReplyScan) {
      ++counters_.other_telegrams;
      continue;
    }
    if (lms2xx::decode_scan(r.value(), decoded_) != Status::kOk || decoded_.count != expected) {
      ++counters_.bad_scans;
      continue;
    }
    HL_TRY(note(fill(decoded_, scan)));
    ++counters_.scans;
    return Status::kOk;
  }
}

}  // namespace hybridloc::hal
