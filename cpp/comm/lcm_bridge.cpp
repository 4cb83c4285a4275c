#include "comm/lcm_bridge.hpp"

#include <pthread.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "comm/lcm_messages.hpp"

namespace quadctl {

namespace lcmt = quadctl_lcm;

namespace {

// The index of a command channel in channels::kCommands.
enum CommandChannel : int { kVel = 0, kMode = 1, kPath = 2, kParams = 3, kPush = 4, kNumCommandChannels };
static_assert(std::size(channels::kCommands) == kNumCommandChannels);

// Room for the largest legal command on the wire (a path with kMaxWaypoints waypoints: 1093 bytes).
constexpr int kMaxRawCommandBytes = 2048;

int64_t wall_utime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void copy_text(char* dst, std::size_t size, const std::string& src) {
  std::snprintf(dst, size, "%s", src.c_str());
}

}  // namespace

// A received command as it came off the wire, for the log (receive thread -> publish thread).
struct LcmBridge::RawCommand {
  int channel = 0;
  int64_t timestamp = 0;
  int size = 0;
  uint8_t data[kMaxRawCommandBytes];
};

LcmBridge::LcmBridge(const LcmBridgeOptions& options)
    : options_(options),
      pushes_(kPushCapacity),
      telemetry_(options.telemetry_capacity),
      robot_states_(options.robot_state_capacity),
      status_(options.status_capacity),
      link_(kLinkCapacity),
      // Never full: a tag is pushed after its element and popped before it, so there are never
      // more tags than elements in the four rings.
      push_order_(options.telemetry_capacity + options.robot_state_capacity + options.status_capacity +
                  kLinkCapacity),
      rx_status_(options.status_capacity) {
  if (options_.log_every_controller_state < 1 || options_.log_every_robot_state < 1 ||
      options_.log_every_timing < 1 || options_.log_every_estimate < 1)
    throw std::invalid_argument("LcmBridge: log decimation must be >= 1");
  if (options_.publish_decimation < 1)
    throw std::invalid_argument("LcmBridge: publish_decimation must be >= 1, got " +
                                std::to_string(options_.publish_decimation));
  lcm_ = std::make_unique<lcm::LCM>(options_.url);
  if (!lcm_->good())
    throw std::runtime_error("LcmBridge: cannot open LCM URL '" + options_.url +
                             "' (udpm:// needs a multicast route: run inside a private network "
                             "namespace, python/quadctl/netns.py)");
  if (!options_.log_path.empty()) {
    log_ = std::make_unique<LcmLogWriter>(options_.log_path, options_.log_max_bytes);
    if (options_.log_commands) {
      if (options_.command_log_capacity < 1)
        throw std::invalid_argument("LcmBridge: command_log_capacity must be >= 1");
      rx_raw_ = std::make_unique<SpscRing<RawCommand>>(options_.command_log_capacity);
      rx_scratch_ = std::make_unique<RawCommand>();
    }
  }
  if (options_.instance_id <= 0)
    throw std::invalid_argument("LcmBridge: instance_id must be > 0, got " +
                                std::to_string(options_.instance_id));
  for (const char* ch : channels::kCommands) lcm_->subscribe(ch, &LcmBridge::on_message, this);
  encode_buffer_.resize(4096);
}

LcmBridge::~LcmBridge() { stop(); }

void LcmBridge::start() {
  if (running_.load()) return;
  if (stop_publish_.load()) throw std::logic_error("LcmBridge: cannot start again after stop()");
  running_ = true;
  receive_thread_ = std::thread(&LcmBridge::receive_loop, this);
  publish_thread_ = std::thread(&LcmBridge::publish_loop, this);
  // Named, so that ps -L, top -H and the tests tell them from the loop's thread (docs/real-robot.md).
  pthread_setname_np(receive_thread_.native_handle(), "lcm-receive");
  pthread_setname_np(publish_thread_.native_handle(), "lcm-publish");
}

void LcmBridge::stop() {
  if (running_.exchange(false)) {
    stop_receive_ = true;  // first: its last status events still get published
    if (receive_thread_.joinable()) receive_thread_.join();
    stop_publish_ = true;
    if (publish_thread_.joinable()) publish_thread_.join();
  }
  stop_publish_ = true;
  if (log_ && !log_->close()) report_log_error();  // flushed, fsync'ed and closed
}

void LcmBridge::flush_log() {
  if (log_ && !log_->flush()) report_log_error();
}

void LcmBridge::report_log_error() {
  quadctl_lcm::status_t st{};  // on the network only: the log is what failed
  to_message(bridge_event(Severity::Fault, "log_error", log_->error()), st);
  send(channels::kStatus, st, true, false);
}

bool LcmBridge::latest_commands(CommandState& out) { return commands_.read(out); }
bool LcmBridge::next_push(PushRequest& out) { return pushes_.try_pop(out); }
// The element first, then its tag: once the publish thread sees the tag, the element is there.
bool LcmBridge::push_telemetry(const Telemetry& t, bool retry) {
  return telemetry_.try_push(t, !retry) && push_order_.try_push(Pushed::Telemetry);
}
bool LcmBridge::push_robot_state(const RobotState& s, bool retry) {
  return robot_states_.try_push(s, !retry) && push_order_.try_push(Pushed::RobotState);
}
bool LcmBridge::push_status(const StatusEvent& e, bool retry) {
  return status_.try_push(e, !retry) && push_order_.try_push(Pushed::Status);
}
bool LcmBridge::push_link_health(double time, const char* backend, const LinkHealth& h) {
  LinkReport r;
  r.time = time;
  std::snprintf(r.backend, sizeof(r.backend), "%s", backend);
  r.health = h;
  return link_.try_push(r) && push_order_.try_push(Pushed::Link);
}

LcmBridgeStats LcmBridge::stats() const {
  LcmBridgeStats s;
  s.received = received_.load();
  s.accepted = accepted_.load();
  s.rejected = rejected_.load();
  s.suppressed_status = suppressed_status_.load();
  s.dropped_telemetry = telemetry_.dropped();
  s.dropped_robot_state = robot_states_.dropped();
  s.dropped_status = status_.dropped() + rx_status_.dropped();
  s.published = published_.load();
  s.publish_errors = publish_errors_.load();
  s.unlogged_oversize = unlogged_oversize_.load();
  s.unlogged_ring_full = unlogged_ring_full_.load();
  if (log_) {
    s.logged = log_->logged();
    s.log_errors = log_->errors();
    s.log_size_limited = log_->size_limited();
    s.log_skipped = log_->skipped();
    s.log_bytes = log_->bytes();
  }
  s.other_instance_commands = other_instance_.load();
  return s;
}

void LcmBridge::receive_loop() {
  while (!stop_receive_.load()) {
    if (lcm_->handleTimeout(20) < 0) {  // error: do not spin
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    report_suppressed(false);  // a window that ended with no new message
  }
  report_suppressed(true);
}

void LcmBridge::queue_raw(const lcm::ReceiveBuffer* rbuf, int channel_index) {
  if (!rx_raw_) return;
  if (rbuf->data_size > static_cast<uint32_t>(kMaxRawCommandBytes)) {  // no legal command is this big
    unlogged_oversize_.fetch_add(1);
    return;
  }
  RawCommand& raw = *rx_scratch_;
  raw.channel = channel_index;
  raw.timestamp = rbuf->recv_utime;
  raw.size = static_cast<int>(rbuf->data_size);
  std::memcpy(raw.data, rbuf->data, rbuf->data_size);
  if (!rx_raw_->try_push(raw)) unlogged_ring_full_.fetch_add(1);
}

StatusEvent LcmBridge::bridge_event(Severity severity, const char* code, const std::string& text) const {
  StatusEvent e;
  e.time = last_time_.load();  // the controller's last time and mode the publish thread saw
  e.severity = severity;
  e.mode = static_cast<ControlMode>(last_mode_.load());
  copy_text(e.code, sizeof e.code, code);
  copy_text(e.text, sizeof e.text, text);
  return e;
}

namespace {
constexpr auto kRejectWindow = std::chrono::seconds(1);
constexpr std::size_t kMaxRepeatedKinds = 16;  // distinct reasons tracked at once
}  // namespace

void LcmBridge::reject(const std::string& channel, const std::string& why) {
  rejected_.fetch_add(1);
  const std::string text = channel + ": " + why;
  const auto now = std::chrono::steady_clock::now();
  report_suppressed(false);
  for (RepeatedRejection& r : repeated_)
    if (r.text == text) {  // seen within the window: count it
      ++r.more;
      suppressed_status_.fetch_add(1);
      return;
    }
  if (repeated_.size() < kMaxRepeatedKinds) repeated_.push_back({text, now, 0});
  rx_status_.try_push(bridge_event(Severity::Warning, "bad_command", text));
}

// Received commands the log missed since the last report: one warning status event (published
// and logged), at most once a second, and a last one at stop.
void LcmBridge::report_unlogged() {
  const uint64_t oversize = unlogged_oversize_.load(), ring = unlogged_ring_full_.load();
  const uint64_t total = oversize + ring;
  if (total == unlogged_reported_) return;
  const uint64_t now = total - unlogged_reported_;
  unlogged_reported_ = total;
  const StatusEvent e =
      bridge_event(Severity::Warning, "command_log_drop",
                   std::to_string(now) + " received commands not in the log (" + std::to_string(total) +
                       " so far: " + std::to_string(oversize) + " over 2048 bytes, " + std::to_string(ring) +
                       " while the log writer was behind)");
  lcmt::status_t st{};
  to_message(e, st);
  send(channels::kStatus, st, true);
}

void LcmBridge::report_suppressed(bool all) {
  const auto now = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < repeated_.size();) {
    RepeatedRejection& r = repeated_[i];
    if (!all && now - r.since < kRejectWindow) {
      ++i;
      continue;
    }
    if (r.more > 0) {
      const double seconds = std::chrono::duration<double>(now - r.since).count();
      char head[64];
      std::snprintf(head, sizeof head, "%llu more in %.1f s, as ", static_cast<unsigned long long>(r.more),
                    seconds);
      rx_status_.try_push(bridge_event(Severity::Warning, "bad_command", head + r.text));
    }
    repeated_.erase(repeated_.begin() + static_cast<long>(i));
  }
}

bool LcmBridge::for_another_instance(int64_t target) {
  if (target == 0 || target == options_.instance_id) return false;
  other_instance_.fetch_add(1);
  return true;
}

namespace {
// check_command with the limits, for the commands that have some.
template <class Msg>
auto check_with(const Msg& m, const CommandLimits& lim, int) -> decltype(check_command(m, lim)) {
  return check_command(m, lim);
}
template <class Msg>
std::string check_with(const Msg& m, const CommandLimits&, long) {
  return check_command(m);
}
}  // namespace

template <class Msg>
bool LcmBridge::decode_and_check(const lcm::ReceiveBuffer* rbuf, Msg& m, std::string& why) {
  why = decode(rbuf, m);  // a path's waypoint count is checked first
  if (why.empty() && for_another_instance(m.target)) return false;
  if (why.empty()) why = check_with(m, options_.limits, 0);
  return true;
}

void LcmBridge::on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  received_.fetch_add(1);
  int index = -1;
  for (int i = 0; i < kNumCommandChannels; ++i)
    if (channel == channels::kCommands[i]) index = i;
  if (index < 0) return;  // not subscribed
  queue_raw(rbuf, index);

  std::string why;
  switch (index) {
    case kVel: {
      lcmt::velocity_command_t m{};
      if (!decode_and_check(rbuf, m, why)) return;  // for another instance
      if (why.empty()) {
        merged_.velocity << m.vx, m.vy, m.wz;
        ++merged_.velocity_seq;
      }
      break;
    }
    case kMode: {
      lcmt::mode_command_t m{};
      if (!decode_and_check(rbuf, m, why)) return;  // for another instance
      if (why.empty()) {
        merged_.mode = static_cast<ModeRequest>(m.mode);
        ++merged_.mode_seq;
        if (merged_.mode == ModeRequest::EStop) ++merged_.estop_seq;  // latched for the controller
      }
      break;
    }
    case kPath: {
      lcmt::path_command_t m{};
      if (!decode_and_check(rbuf, m, why)) return;  // for another instance
      if (why.empty()) {
        merged_.path = to_path_spec(m);
        ++merged_.path_seq;
      }
      break;
    }
    case kPush: {  // not a state: each accepted push is queued once for the loop
      lcmt::push_command_t m{};
      if (!decode_and_check(rbuf, m, why)) return;  // for another instance
      if (why.empty()) {
        PushRequest p;
        for (int k = 0; k < 3; ++k) p.force[k] = m.force[k];
        p.duration = m.duration;
        if (!pushes_.try_push(p, false))
          why =
              "push command: " + std::to_string(kPushCapacity) + " pushes already wait for the control loop";
      }
      if (why.empty()) {
        accepted_.fetch_add(1);
        return;
      }
      break;
    }
    case kParams: {
      lcmt::parameter_command_t m{};
      if (!decode_and_check(rbuf, m, why)) return;  // for another instance
      if (why.empty()) {
        merge_parameters(m, merged_.params);
        ++merged_.params_seq;
      }
      break;
    }
  }
  if (!why.empty()) {
    reject(channel, why);
    return;
  }
  accepted_.fetch_add(1);
  commands_.write(merged_);
}

void LcmBridge::write_log(const char* channel, const void* data, int size, int64_t timestamp) {
  if (!log_) return;
  switch (log_->write(channel, data, size, timestamp)) {
    case LcmLogWriter::Result::LimitReached: log_size_limit(); break;
    case LcmLogWriter::Result::Failed: report_log_error(); break;
    case LcmLogWriter::Result::Written:
    case LcmLogWriter::Result::Dropped: break;
  }
}

// The log reached log_max_bytes: a last warning, out on the network and the last event of the log.
void LcmBridge::log_size_limit() {
  char text[kStatusTextSize];
  std::snprintf(text, sizeof text,
                "log '%s' reached --log-max-size (%llu bytes): logging stopped, the run goes on",
                options_.log_path.c_str(), static_cast<unsigned long long>(options_.log_max_bytes));
  std::fprintf(stderr, "quadctl: %s\n", text);
  lcmt::status_t st{};
  to_message(bridge_event(Severity::Warning, "log_size_limit", text), st);
  st.instance = options_.instance_id;
  const int n = st.getEncodedSize();
  std::vector<uint8_t> buf(n);  // the publish thread, once
  st.encode(buf.data(), 0, n);
  lcm_->publish(channels::kStatus, buf.data(), n);
  if (log_->write_last(channels::kStatus, buf.data(), n,
                       options_.log_message_time ? st.utime : wall_utime()) == LcmLogWriter::Result::Failed)
    report_log_error();
}

template <class Msg>
void LcmBridge::send(const char* channel, Msg& msg, bool to_network, bool to_log) {
  msg.instance = options_.instance_id;
  const int n = msg.getEncodedSize();
  if (encode_buffer_.size() < std::size_t(n)) encode_buffer_.resize(n);
  if (msg.encode(encode_buffer_.data(), 0, n) != n) {
    publish_errors_.fetch_add(1);
    return;
  }
  if (to_network) {
    if (lcm_->publish(channel, encode_buffer_.data(), n) == 0) published_.fetch_add(1);
    else publish_errors_.fetch_add(1);
  }
  if (to_log)
    write_log(channel, encode_buffer_.data(), n, options_.log_message_time ? msg.utime : wall_utime());
}

void LcmBridge::publish_loop() {
  auto t = std::make_unique<Telemetry>();
  auto s = std::make_unique<RobotState>();
  auto raw = std::make_unique<RawCommand>();
  StatusEvent e;
  Pushed which{};
  lcmt::controller_state_t cs{};
  lcmt::timing_t tm{};
  lcmt::body_estimate_t be{};
  lcmt::robot_state_t rs{};
  lcmt::status_t st{};
  lcmt::link_health_t lh{};
  LinkReport link;
  const int decimation = options_.publish_decimation;
  auto last_flush = std::chrono::steady_clock::now();

  for (;;) {
    // Read the flag first: whatever was queued before stop() is still sent.
    const bool stopping = stop_publish_.load();
    bool any = false;
    while (rx_raw_ && rx_raw_->try_pop(*raw)) {
      any = true;
      // With message time stamps (simulated runs) a received command is stamped with the
      // controller time it arrived at, so the log's clock stays one clock.
      write_log(channels::kCommands[raw->channel], raw->data, raw->size,
                options_.log_message_time ? utime_of(last_time_.load()) : raw->timestamp);
    }
    // The control thread's messages in the order it pushed them (a simulated run gives the
    // same log every time).
    while (push_order_.try_pop(which)) {
      any = true;
      switch (which) {
        case Pushed::Status:
          status_.try_pop(e);
          to_message(e, st);
          send(channels::kStatus, st, true);
          break;
        case Pushed::Link:
          link_.try_pop(link);
          to_message(link.time, link.backend, link.health, lh);
          send(channels::kLink, lh, true);
          break;
        case Pushed::RobotState:
          robot_states_.try_pop(*s);
          to_message(*s, rs);
          send(channels::kRobotState, rs, robot_state_count_++ % decimation == 0,
               log_robot_count_++ % options_.log_every_robot_state == 0);
          break;
        case Pushed::Telemetry: {
          telemetry_.try_pop(*t);
          last_time_.store(t->time);
          last_mode_.store(static_cast<uint8_t>(t->mode));
          to_message(*t, cs);
          const bool cs_to_network = telemetry_count_++ % decimation == 0;
          const bool cs_to_log = log_controller_count_++ % options_.log_every_controller_state == 0;
          if (options_.log_timing) {
            send(channels::kControllerState, cs, cs_to_network, cs_to_log);
          } else {  // measured timing to the network, zeros to the log (deterministic logs)
            if (cs_to_network) send(channels::kControllerState, cs, true, false);
            cs.compute_time = 0.0;
            cs.period_error = 0.0;
            if (cs_to_log) send(channels::kControllerState, cs, false, true);
          }
          if (t->has_estimate) {  // the estimator's tick, right after the controller's
            to_message(*t, be);
            send(channels::kEstimate, be, estimate_count_++ % decimation == 0,
                 log_estimate_count_++ % options_.log_every_estimate == 0);
          }
          to_message(*t, tm);
          send(channels::kTiming, tm, true,
               options_.log_timing && log_timing_count_++ % options_.log_every_timing == 0);
          break;
        }
      }
    }
    while (rx_status_.try_pop(e)) {  // the receive thread's events (rejected commands)
      any = true;
      to_message(e, st);
      send(channels::kStatus, st, true);
    }
    const auto now = std::chrono::steady_clock::now();
    if (log_ && now - last_flush > std::chrono::seconds(1)) {
      report_unlogged();
      flush_log();
      last_flush = now;
    }
    if (stopping) {
      report_unlogged();
      break;
    }
    if (!any) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

}  // namespace quadctl
