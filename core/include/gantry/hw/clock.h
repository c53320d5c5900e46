#pragma once
// Time as the gantry sees it. Real backends use the steady clock; the simulation runs a virtual clock
// that advances by the physical duration of what it simulates and sleeps that duration times its time
// scale (0 = instant), so reported times stay physical however fast a test runs.
namespace gantry::hw {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now_s() const = 0;
  // Lets `duration_s` of gantry time pass (sleeps on hardware).
  virtual void wait_s(double duration_s) = 0;
};

}  // namespace gantry::hw
