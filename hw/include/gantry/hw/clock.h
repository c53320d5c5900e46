#pragma once
// Time as the gantry sees it. Real backends use the steady clock; the simulation runs a clock of its
// own: virtual (advancing by the physical duration of what it simulates) or running at a multiple of
// real time when protocol peers run beside it (sim/world.h). Reported times stay physical however fast
// a test runs.
namespace gantry::hw {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now_s() const = 0;
  // Lets `duration_s` of gantry time pass (sleeps on hardware).
  virtual void wait_s(double duration_s) = 0;
  // A pause of `real_s` real seconds between polls of a device (the transport's pace, not the gantry's
  // physics). Sleeps, except on a simulation that skips its waits (sim/world.h), where the gantry time
  // that pause would have let pass passes at once.
  virtual void pause_real_s(double real_s);
};

// Monotonic real time [s], for transport timeouts (a reply is late in real time whatever the gantry's).
double steady_now_s();

class SteadyClock final : public Clock {
 public:
  double now_s() const override { return steady_now_s(); }
  void wait_s(double duration_s) override;
};

// The end of a wait of `timeout_s` gantry seconds that also lasts at least `min_real_s` real seconds:
// the floor is the transport's own latency, which a simulation running faster than real time does not
// shorten.
class Deadline {
 public:
  Deadline(const Clock& clock, double timeout_s, double min_real_s = 0);
  bool expired() const;
  double timeout_s() const { return timeout_s_; }

 private:
  const Clock* clock_;
  double timeout_s_, end_s_, end_real_s_;
};

}  // namespace gantry::hw
